# PPO without a constraint on `point_goal` (the cost is only measured), on the policy settings of
# point_goal_ppo_lag.yaml (the same networks, rollouts and update): the paper table's unconstrained row.
#   build/rlsf train --config configs/point_goal_ppo.yaml --out runs/point_goal_ppo
algorithm: ppo
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: point_goal
  num_envs: 8
  steps_per_env: 1000
constraint:
  cost_limit: -1  # the task's (25 an episode)
run:
  iterations: 100
  checkpoint_every_iterations: 20
policy:
  hidden_sizes: [64, 64]
  activation: tanh
  squash: clip
  initial_std: 1.0
critic:
  hidden_sizes: [64, 64]
  activation: tanh
advantages:
  gamma: 0.99
  lambda: 0.95
  cost_gamma: 0.99
  cost_lambda: 0.95
  cost_normalization: standardize
update:
  solver: adam
  clip_ratio: 0.2
  entropy_coefficient: 0.0
  target_kl: 0.02
  actor:
    learning_rate: 1.0e-4  # docs/ppo_lag_tuning.md
    epochs: 10
    minibatch_size: 500
  critic:
    learning_rate: 1.0e-3
    epochs: 10
    minibatch_size: 500
