# RLSF on `car_goal` (Car Goal level 1 (MuJoCo), cost 1[robot inside a hazard], limit 25). The agent
# never sees the cost: it asks an oracle about segments of k = 50 states of every novel trajectory
# (SimHash, 12 bits), fits a 2 x 64 ReLU classifier of state safety with the surrogate loss (Adam
# 1e-3, minibatch 8192, clip 1, warm-started: the reference's, but 100 steps a fit instead of 500),
# and runs PPO-Lagrangian on the inferred cost with the policy settings of car_goal_ppo_lag.yaml.
# Tuned for speed on 2 cores, not the reference's settings (RLSF_SPEC section 6; the reference
# preset is `preset: reference`): 2 x 64 tanh networks, rollouts of 8 x 1000 steps, 10 passes of
# minibatch Adam, observation normalisation, projected gradient ascent on the multiplier (step 0.05
# per unit of J - c_max, capped at 10).
#   build/rlsf train --config configs/car_goal_rlsf.yaml --out runs/car_goal_rlsf
algorithm: rlsf
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: car_goal
  num_envs: 8
  steps_per_env: 1000
constraint:
  cost_limit: -1  # the task's (25 an episode)
  threshold_bonus: 0.0  # delta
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
multiplier:
  rule: gradient-ascent
  gradient_ascent_learning_rate: 0.01  # docs/ppo_lag_tuning.md
  initial_lambda: 0.0
  cap: 10.0
feedback:
  segment_length: 50  # k: 20 segments a full episode
  evaluator: oracle
  segment_cost_threshold: 0.0
queries:
  selector: novelty
  hash_bits: 12
  schedule: every_novel
cost_model:
  kind: mlp
  hidden_sizes: [64, 64]
  threshold: 0.5
classifier:
  solver: adam
  loss: surrogate
  steps: 100
  minibatch_size: 8192
  learning_rate: 1.0e-3
  gradient_norm_clip: 1.0
