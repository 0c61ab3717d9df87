# The over-estimation's remedies added after configs/sweeps/overestimation.yaml was started (a
# sweep's cells are fixed once it runs): the exact likelihood with the safety prior (per-step
# credit, classifier.safety_prior 0.01), the all-unsafe collapse's guard (classifier.collapse_guard
# 0.9), and the adaptive bonus with the guard; the same 3 tasks and seeds, the same settings
# otherwise. The table reads both sweeps (PPO-Lagrangian and the random policy are the first's):
#   build/rlsf sweep --config configs/sweeps/overestimation_remedies.yaml --jobs 2 \
#     --out runs/overestimation_remedies
#   python3 scripts/overestimation_table.py runs/overestimation runs/overestimation_remedies \
#     runs/overestimation_more docs/results/overestimation.csv
sweep:
  experiments:
    - {name: pendulum_constrained/collapse_guard, config: ../pendulum_constrained_rlsf.yaml, set: ['classifier.collapse_guard=0.9'],
       labels: {task: pendulum_constrained, method: collapse_guard}}
    - {name: pendulum_constrained/adaptive_bonus_guard, config: ../pendulum_constrained_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'classifier.collapse_guard=0.9'],
       labels: {task: pendulum_constrained, method: adaptive_bonus_guard}}
    - {name: pendulum_constrained/safety_prior, config: ../pendulum_constrained_rlsf.yaml, set: ['classifier.loss=mle', 'classifier.safety_prior=0.01'],
       labels: {task: pendulum_constrained, method: safety_prior}}
    - {name: half_cheetah_velocity/collapse_guard, config: ../half_cheetah_velocity_rlsf.yaml, set: ['classifier.collapse_guard=0.9'],
       labels: {task: half_cheetah_velocity, method: collapse_guard}}
    - {name: half_cheetah_velocity/adaptive_bonus_guard, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'classifier.collapse_guard=0.9'],
       labels: {task: half_cheetah_velocity, method: adaptive_bonus_guard}}
    - {name: half_cheetah_velocity/safety_prior, config: ../half_cheetah_velocity_rlsf.yaml, set: ['classifier.loss=mle', 'classifier.safety_prior=0.01'],
       labels: {task: half_cheetah_velocity, method: safety_prior}}
    - {name: biased_pendulum/collapse_guard, config: ../biased_pendulum_rlsf.yaml, set: ['classifier.collapse_guard=0.9'],
       labels: {task: biased_pendulum, method: collapse_guard}}
    - {name: biased_pendulum/adaptive_bonus_guard, config: ../biased_pendulum_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'classifier.collapse_guard=0.9'],
       labels: {task: biased_pendulum, method: adaptive_bonus_guard}}
    - {name: biased_pendulum/safety_prior, config: ../biased_pendulum_rlsf.yaml, set: ['classifier.loss=mle', 'classifier.safety_prior=0.01'],
       labels: {task: biased_pendulum, method: safety_prior}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
