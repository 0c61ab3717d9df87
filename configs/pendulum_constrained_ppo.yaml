# PPO, unconstrained, on `pendulum_constrained` (Pendulum-v1 with cost 1[|th'| > 5 rad/s], limit
# 5 violation steps an episode): the half of the constrained pair that ignores the cost. Its
# greedy swing-up passes the bottom too fast and ends above the limit (about 7 to 8 violation
# steps an episode at a return near -150); pendulum_constrained_ppo_lag.yaml, the same settings
# with the Lagrangian, ends within it.
# Settings tuned for our budget (not the RLSF reference): RLtools' Pendulum setting with
# gamma 0.99, 8 envs x 1024 steps an iteration, 200 iterations = 1,638,400 env steps.
#   build/rlsf train --config configs/pendulum_constrained_ppo.yaml --out runs/pc_ppo
algorithm: ppo
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: pendulum_constrained
  num_envs: 8
  steps_per_env: 1024
constraint:
  cost_limit: -1  # the task's: 5 violation steps an episode
run:
  iterations: 200
  checkpoint_every_iterations: 50
policy:
  hidden_sizes: [64, 64]
  activation: relu
  squash: clip
  initial_std: 2.0
critic:
  hidden_sizes: [64, 64]
  activation: relu
advantages:
  gamma: 0.99
  lambda: 0.95
update:
  solver: adam
  clip_ratio: 0.2
  entropy_coefficient: 0.0
  target_kl: 0.0
  actor:
    learning_rate: 1.0e-3
    epochs: 2
    minibatch_size: 256
  critic:
    learning_rate: 1.0e-3
    epochs: 2
    minibatch_size: 256
