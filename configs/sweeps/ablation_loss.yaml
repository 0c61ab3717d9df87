# Ablation (issue "The paper's baselines and its ablations", RLSF_SPEC sections 3 and 8): the
# surrogate (Eq. 4, the reference) against the exact segment likelihood (Eq. 3) in the loop, at
# each task's segment length and on whole episodes (k = T: 500 steps on point_circle, 1,000 on
# half_cheetah_velocity), each task's RLSF config otherwise (novelty, 800,000 env steps).
# classifier.report_gradient_norms puts both losses' gradient norms, per state, at the parameters
# each fit starts from, in metrics.csv (surrogate_gradient_norm, mle_gradient_norm): the
# rebuttal's figure, Eq. 3's gradient vanishing on long unsafe segments, measured in the loop
# beside the theory check gradient_degeneracy. 3 seeds.
#   build/rlsf sweep --config configs/sweeps/ablation_loss.yaml --jobs 2 --out runs/ablation_loss
sweep:
  experiments:
    - {name: point_circle/surrogate_k25, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=surrogate'], labels: {task: point_circle, method: surrogate_k25}}
    - {name: point_circle/mle_k25, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=mle'], labels: {task: point_circle, method: mle_k25}}
    - {name: point_circle/surrogate_kT, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=surrogate', 'feedback.segment_length=0'],
       labels: {task: point_circle, method: surrogate_kT}}
    - {name: point_circle/mle_kT, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=mle', 'feedback.segment_length=0'],
       labels: {task: point_circle, method: mle_kT}}
    - {name: half_cheetah_velocity/surrogate_k50, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=surrogate'],
       labels: {task: half_cheetah_velocity, method: surrogate_k50}}
    - {name: half_cheetah_velocity/mle_k50, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=mle'], labels: {task: half_cheetah_velocity, method: mle_k50}}
    - {name: half_cheetah_velocity/surrogate_kT, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=surrogate', 'feedback.segment_length=0'],
       labels: {task: half_cheetah_velocity, method: surrogate_kT}}
    - {name: half_cheetah_velocity/mle_kT, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=mle', 'feedback.segment_length=0'],
       labels: {task: half_cheetah_velocity, method: mle_kT}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10, classifier.report_gradient_norms=true]
  table: paper  # paper_table.csv: task, method (surrogate_k25, mle_kT, ...), seed, return, ...
