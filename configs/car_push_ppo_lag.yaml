# PPO-Lagrangian with the true cost on `car_push` (Car Push level 1 (MuJoCo), cost 1[robot inside a
# hazard], limit 25): the upper bound RLSF is measured against. Tuned for speed on 2 cores, not the
# reference's settings (RLSF_SPEC section 6; the reference preset is `preset: reference`): 2 x 64
# tanh networks, rollouts of 8 x 1000 steps, 10 passes of minibatch Adam, observation normalisation,
# projected gradient ascent on the multiplier (step 0.05 per unit of J - c_max, capped at 10).
#   build/rlsf train --config configs/car_push_ppo_lag.yaml --out runs/car_push_ppo_lag
algorithm: ppo_lagrangian
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: car_push
  num_envs: 8
  steps_per_env: 1000
constraint:
  cost_limit: -1  # the task's (25 an episode)
  learner_limit_offset: 0.0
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
    learning_rate: 3.0e-4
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
