# The oracle's threshold-bonus grid widened (configs/sweeps/overestimation.yaml stops at 8; on
# pendulum_constrained and half_cheetah_velocity the learnt episode cost is 8 to 20 times the true
# one, so the bonus that uses the limit can lie beyond it): delta 16 and 32 on the same 3 tasks and
# seeds. scripts/overestimation_table.py picks the oracle's delta over both grids.
#   build/rlsf sweep --config configs/sweeps/overestimation_deltas.yaml --jobs 2 \
#     --out runs/overestimation_deltas
sweep:
  experiments:
    - {name: pendulum_constrained/fixed_delta_16, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: pendulum_constrained, method: fixed_delta_16}}
    - {name: pendulum_constrained/fixed_delta_32, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: pendulum_constrained, method: fixed_delta_32}}
    - {name: half_cheetah_velocity/fixed_delta_16, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_16}}
    - {name: half_cheetah_velocity/fixed_delta_32, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_32}}
    - {name: biased_pendulum/fixed_delta_16, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=16'],
       labels: {task: biased_pendulum, method: fixed_delta_16}}
    - {name: biased_pendulum/fixed_delta_32, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: biased_pendulum, method: fixed_delta_32}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
