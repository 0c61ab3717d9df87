rlsf_add_library(rlsf_cost_learning
  SOURCES
    feedback.cpp
    # evaluators, buffers, novelty and selectors
    evaluators.cpp buffers.cpp novelty.cpp selectors.cpp
    # the learnt cost's over-estimation (the adaptive bonus)
    overestimation.cpp
    # models, losses and the fitter
    losses.cpp cost_model.cpp fitter.cpp model_file.cpp
    # what redraws a query file's segments (task, reset seeds, actions)
    replay_file.cpp
    # the learning baselines' density-ratio classifier
    density_ratio.cpp
  DEPS rlsf_solvers rlsf_core fmt::fmt
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
