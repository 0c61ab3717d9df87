rlsf_add_library(rlsf_theory_checks
  SOURCES
    report.cpp registry.cpp tabular_cmdp.cpp
    # one file a statement (RLSF_SPEC section 4)
    surrogate_bound.cpp optimal_classifier.cpp overestimation.cpp feasibility.cpp
    gradient_degeneracy.cpp threshold_bonus.cpp adaptive_bonus.cpp noise_and_soft_labels.cpp
  DEPS rlsf_cost_learning rlsf_solvers rlsf_core
  PRIVATE_DEPS fmt::fmt)
