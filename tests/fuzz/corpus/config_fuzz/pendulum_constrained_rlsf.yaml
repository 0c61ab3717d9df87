# RLSF on `pendulum_constrained` (cost 1[|th'| > 5 rad/s], limit 5 violation steps an episode): the
# agent never sees the cost; it asks an oracle about segments of novel trajectories, fits a 2 x 64
# classifier of state safety with the surrogate loss, and runs PPO-Lagrangian on the inferred cost.
# The policy settings are those of pendulum_constrained_ppo_lag.yaml (tuned for speed, not the
# reference) without its safety margin; the cost learner keeps the reference's settings except the
# segment length (k = 10 of the horizon's 200 steps) and 200 Adam steps a fit.
#   build/rlsf train --config configs/pendulum_constrained_rlsf.yaml --out runs/pc_rlsf
algorithm: rlsf
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: pendulum_constrained
  num_envs: 8
  steps_per_env: 1024
constraint:
  cost_limit: -1  # the task's: 5 violation steps an episode
  threshold_bonus: 0.0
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
feedback:
  segment_length: 10
  evaluator: oracle
queries:
  selector: novelty
  schedule: every_novel
cost_model:
  kind: mlp
  hidden_sizes: [64, 64]
classifier:
  solver: adam
  loss: surrogate
  steps: 200
  minibatch_size: 8192
