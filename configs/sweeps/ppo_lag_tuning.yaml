# PPO-Lagrangian tuned before the paper table (issue: honest baselines): on each task, the actor's
# learning rate x the multiplier's ascent rate, 2 seeds (101, 102: not the table's), the tasks'
# own configs otherwise (100 iterations of 8 x 1,000 steps). The setting each task keeps is the
# best return among the settings whose violation rate is within 1 point of the lowest on that
# task (docs/ppo_lag_tuning.md); RLSF then takes the same policy settings.
# This file: the tasks outside Safety-Gymnasium's navigation; ppo_lag_tuning_navigation.yaml the
# Circle, Goal and Push tasks.
#   build/rlsf sweep --config configs/sweeps/ppo_lag_tuning.yaml --jobs 2 --out runs/ppo_lag_tuning
sweep:
  experiments:
    - {name: biased_pendulum, config: ../biased_pendulum_ppo_lag.yaml, labels: {task: biased_pendulum, method: ppo_lag}}
    - {name: blocked_swimmer, config: ../blocked_swimmer_ppo_lag.yaml, labels: {task: blocked_swimmer, method: ppo_lag}}
    - {name: half_cheetah_velocity, config: ../half_cheetah_velocity_ppo_lag.yaml, labels: {task: half_cheetah_velocity, method: ppo_lag}}
    - {name: hopper_velocity, config: ../hopper_velocity_ppo_lag.yaml, labels: {task: hopper_velocity, method: ppo_lag}}
    - {name: walker2d_velocity, config: ../walker2d_velocity_ppo_lag.yaml, labels: {task: walker2d_velocity, method: ppo_lag}}
    - {name: driver_blocked, config: ../driver_blocked_ppo_lag.yaml, labels: {task: driver_blocked, method: ppo_lag}}
    - {name: driver_two_lanes, config: ../driver_two_lanes_ppo_lag.yaml, labels: {task: driver_two_lanes, method: ppo_lag}}
    - {name: driver_lane_change, config: ../driver_lane_change_ppo_lag.yaml, labels: {task: driver_lane_change, method: ppo_lag}}
  grid:
    update.actor.learning_rate: [1.0e-4, 3.0e-4, 1.0e-3]
    multiplier.gradient_ascent_learning_rate: [0.01, 0.05, 0.2]
  seeds: 2
  seed_base: 101
  set: [run.checkpoint_every_iterations=0]
