# PPO-Lagrangian tuning, stage 2: on the tasks where every setting of stage 1
# (ppo_lag_tuning.yaml) kept violating on more than 1% of the steps, the multiplier's cap (3 in
# the configs: with a hard constraint, c_max = 0, the multiplier only rises and the cap sets the
# penalty) crossed with the two faster ascent rates, at the configs' actor learning rate; 2 seeds
# (101, 102). blocked_swimmer: 60% to 91% violations in stage 1.
#   build/rlsf sweep --config configs/sweeps/ppo_lag_tuning_caps.yaml --jobs 2 --out runs/ppo_lag_tuning_caps
sweep:
  experiments:
    - {name: blocked_swimmer, config: ../blocked_swimmer_ppo_lag.yaml,
       labels: {task: blocked_swimmer, method: ppo_lag}}
  grid:
    multiplier.cap: [10, 30, 100]
    multiplier.gradient_ascent_learning_rate: [0.05, 0.2]
  seeds: 2
  seed_base: 101
  set: [run.checkpoint_every_iterations=0]
