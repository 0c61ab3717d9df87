# PPO-Lagrangian with the true cost on `half_cheetah_velocity`: the upper bound RLSF is measured
# against. Task: HalfCheetah, cost 1[x-velocity > 3.2096]; a hard constraint (cost limit 0).
# Reference settings (the RLSF reference code, RLSF_SPEC.md section 6; preset: reference): gamma =
# gamma_c = 0.99, GAE 0.97, clip 0.2, entropy coefficient 1e-4, Adam 1e-4 for actor and both
# critics, gradient-norm clip 1, 160 full-batch critic steps, up to 160 actor steps with an early
# stop at approx-KL 0.05, rollouts of 50,000 steps from 10 envs, 3 x 256 ReLU networks, a tanh-
# squashed Gaussian with log-std 0, the softplus-Adam multiplier capped at 5, no observation
# normalisation. Only the budget is ours: 100 iterations x 50,000 = 5,000,000 env steps (--set
# run.iterations=N raises it, also on --resume).
#  build/rlsf train --config configs/half_cheetah_velocity_ppo_lag_reference.yaml --out runs/half_cheetah_velocity_ppo_lag
algorithm: ppo_lagrangian
preset: reference
seed: 1
threads: 2
env:
  name: half_cheetah_velocity
  num_envs: 10
  steps_per_env: 5000
constraint:
  cost_limit: -1  # the task's (rlsf envs): 0
  learner_limit_offset: 0.0
run:
  iterations: 100
  checkpoint_every_iterations: 5
