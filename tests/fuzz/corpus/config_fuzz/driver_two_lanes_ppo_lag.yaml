# PPO-Lagrangian with the true cost on `driver_two_lanes` (Driver TwoLanes (closeness, speed, road
# and frame costs)): the upper bound RLSF is measured against. Tuned for speed on 2 cores, not the
# reference's settings (RLSF_SPEC section 6; the reference preset is `preset: reference`): 2 x 64
# tanh networks, rollouts of 8 x 1000 steps, 10 passes of minibatch Adam, observation normalisation,
# projected gradient ascent on the multiplier (step 0.01 per unit of J - c_max, capped at 3: with
# c_max = 0 the multiplier only rises, so the cap sets the penalty).
#   build/rlsf train --config configs/driver_two_lanes_ppo_lag.yaml --out runs/driver_two_lanes_ppo_lag
algorithm: ppo_lagrangian
seed: 1
threads: auto  # the machine's cores (any count gives the same results)
env:
  name: driver_two_lanes
  num_envs: 8
  steps_per_env: 1000
constraint:
  cost_limit: -1  # the task's (0: a hard constraint)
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
  gradient_ascent_learning_rate: 0.01
  initial_lambda: 0.0
  cap: 3.0
