# The Eq. 3 against Eq. 4 ablation's figure (the rebuttal's): the first 10 fits on whole episodes
# (k = T) of point_circle (500 steps) and half_cheetah_velocity (1,000), with the surrogate and
# with the exact likelihood, each task's RLSF config otherwise, and both losses' gradient norms
# and their unsafe labels' parts at the parameters each fit starts from (metrics
# surrogate_gradient_norm, mle_gradient_norm, surrogate_unsafe_gradient_norm,
# mle_unsafe_gradient_norm). The first fit of a seed starts from the same parameters and data
# under both losses. The whole runs of both losses are configs/sweeps/ablation_loss.yaml. 3 seeds.
#   build/rlsf sweep --config configs/sweeps/ablation_loss_first_fits.yaml --jobs 2 \
#     --out runs/ablation_loss_first_fits
sweep:
  experiments:
    - {name: point_circle/surrogate_kT, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=surrogate'], labels: {task: point_circle, method: surrogate_kT}}
    - {name: point_circle/mle_kT, config: ../point_circle_rlsf.yaml,
       set: ['classifier.loss=mle'], labels: {task: point_circle, method: mle_kT}}
    - {name: half_cheetah_velocity/surrogate_kT, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=surrogate'],
       labels: {task: half_cheetah_velocity, method: surrogate_kT}}
    - {name: half_cheetah_velocity/mle_kT, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['classifier.loss=mle'], labels: {task: half_cheetah_velocity, method: mle_kT}}
  seeds: 3
  set: [feedback.segment_length=0, run.iterations=10, classifier.report_gradient_norms=true]
  table: paper
