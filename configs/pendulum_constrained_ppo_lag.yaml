# PPO-Lagrangian with the true cost on `pendulum_constrained` (cost 1[|th'| > 5 rad/s], limit 5
# violation steps an episode): the half of the constrained pair that meets the limit, where PPO with
# the same settings (pendulum_constrained_ppo.yaml) does not. Settings tuned for our budget (not the
# RLSF reference): those of pendulum_constrained_ppo.yaml, plus projected gradient ascent on the
# multiplier (step 0.1 per unit of J - d, cap 20: the reference's cap of 5 binds on this task and
# leaves the cost above the limit), standardised cost advantages, and a safety margin: the learner
# is given the limit 5 - 2 = 3, because the per-iteration episode cost of a Lagrangian method
# oscillates around the limit it is given (per-episode costs here have a standard deviation of about
# 3.5).
#   build/rlsf train --config configs/pendulum_constrained_ppo_lag.yaml --out runs/pc_ppo_lag
algorithm: ppo_lagrangian
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: pendulum_constrained
  num_envs: 8
  steps_per_env: 1024
constraint:
  cost_limit: -1  # the task's: 5 violation steps an episode
  learner_limit_offset: -2.0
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
  cost_gamma: 0.99
  cost_lambda: 0.95
  cost_normalization: standardize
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
multiplier:
  rule: gradient-ascent
  gradient_ascent_learning_rate: 0.1
  initial_lambda: 0.0
  cap: 20.0
