# The third part of the over-estimation comparison (a sweep's cells are fixed once it runs): the
# oracle's threshold-bonus grid widened (configs/sweeps/overestimation.yaml stops at 8; on
# pendulum_constrained and half_cheetah_velocity the learnt episode cost is 8 to 20 times the true
# one, so the bonus that uses the limit can lie beyond it) to delta 16 and 32, and the adaptive
# bonus's form rollout (b_hat from state labels of the current rollout's learnt-unsafe steps), alone
# and with the collapse guard; the same 3 tasks and seeds. scripts/overestimation_table.py picks
# the oracle's delta over both grids.
#   build/rlsf sweep --config configs/sweeps/overestimation_more.yaml --jobs 2 \
#     --out runs/overestimation_more
sweep:
  experiments:
    - {name: pendulum_constrained/adaptive_rollout, config: ../pendulum_constrained_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout'],
       labels: {task: pendulum_constrained, method: adaptive_rollout}}
    - {name: pendulum_constrained/adaptive_rollout_guard, config: ../pendulum_constrained_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout', 'classifier.collapse_guard=0.9'],
       labels: {task: pendulum_constrained, method: adaptive_rollout_guard}}
    - {name: pendulum_constrained/fixed_delta_16, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: pendulum_constrained, method: fixed_delta_16}}
    - {name: pendulum_constrained/fixed_delta_32, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: pendulum_constrained, method: fixed_delta_32}}
    - {name: half_cheetah_velocity/adaptive_rollout, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout'],
       labels: {task: half_cheetah_velocity, method: adaptive_rollout}}
    - {name: half_cheetah_velocity/adaptive_rollout_guard, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout', 'classifier.collapse_guard=0.9'],
       labels: {task: half_cheetah_velocity, method: adaptive_rollout_guard}}
    - {name: half_cheetah_velocity/fixed_delta_16, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_16}}
    - {name: half_cheetah_velocity/fixed_delta_32, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_32}}
    - {name: biased_pendulum/adaptive_rollout, config: ../biased_pendulum_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout'],
       labels: {task: biased_pendulum, method: adaptive_rollout}}
    - {name: biased_pendulum/adaptive_rollout_guard, config: ../biased_pendulum_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout', 'classifier.collapse_guard=0.9'],
       labels: {task: biased_pendulum, method: adaptive_rollout_guard}}
    - {name: biased_pendulum/fixed_delta_16, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: biased_pendulum, method: fixed_delta_16}}
    - {name: biased_pendulum/fixed_delta_32, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: biased_pendulum, method: fixed_delta_32}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
