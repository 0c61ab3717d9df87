# PPO on `pendulum` (Gymnasium's Pendulum-v1) with RLtools' published setting: 4 envs x 1024
# steps an iteration, 75 iterations = 307,200 env steps, 2 x 64 ReLU actor and critic, minibatch
# 256, 2 epochs, Adam 1e-3, gamma 0.9, GAE 0.95, clip 0.2, initial std 2.0.
# Settings tuned for our budget (not the RLSF reference); the same as bench/algorithms.
#   build/rlsf train --config configs/pendulum_ppo.yaml --out runs/pendulum_ppo
algorithm: ppo
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: pendulum
  num_envs: 4
  steps_per_env: 1024
run:
  iterations: 75
  checkpoint_every_iterations: 25
policy:
  hidden_sizes: [64, 64]
  activation: relu
  squash: clip
  initial_std: 2.0
critic:
  hidden_sizes: [64, 64]
  activation: relu
advantages:
  gamma: 0.9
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
