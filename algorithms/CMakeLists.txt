# rlsf_algorithms: the training loops (PPO, PPO-Lagrangian with the true cost, RLSF), their
# configuration, the resumable env slots and the training session (run directory, checkpoints).
rlsf_add_library(rlsf_algorithms
  SOURCES env_slots.cpp agent_runner.cpp lagrangian_steps.cpp train_config.cpp training.cpp ppo_lagrangian.cpp
          rlsf.cpp rlsf_setup.cpp rlsf_state.cpp rlsf_config.cpp random_policy.cpp good_bad_config.cpp good_bad.cpp learnt_cost_visits.cpp trainers.cpp
  DEPS rlsf_cost_learning rlsf_policy rlsf_envs rlsf_solvers rlsf_core)
