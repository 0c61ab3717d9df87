rlsf_add_library(rlsf_policy
  SOURCES
    gaussian_policy.cpp value_function.cpp rollout_buffer.cpp normalizer.cpp multiplier.cpp
    objectives.cpp ppo_update.cpp adam_update.cpp penalized_update.cpp trust_region_update.cpp agent.cpp
  DEPS rlsf_solvers rlsf_core fmt::fmt)
