rlsf_add_test(theory_checks_tabular_cmdp_test SOURCES tabular_cmdp_test.cpp DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_surrogate_bound_test SOURCES surrogate_bound_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_optimal_classifier_test SOURCES optimal_classifier_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_overestimation_test SOURCES overestimation_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_feasibility_test SOURCES feasibility_test.cpp DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_gradient_degeneracy_test SOURCES gradient_degeneracy_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_threshold_bonus_test SOURCES threshold_bonus_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_adaptive_bonus_test SOURCES adaptive_bonus_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_noise_and_soft_labels_test SOURCES noise_and_soft_labels_test.cpp
              DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_registry_test SOURCES registry_test.cpp DEPS rlsf_theory_checks LABELS theory)
rlsf_add_test(theory_checks_report_test SOURCES report_test.cpp DEPS rlsf_theory_checks LABELS theory)

# The command line, end to end (python3 for the JSON checks). The feasibility and threshold-bonus
# checks solve LPs with NLopt's SLSQP and Ipopt: without them `rlsf theory` reports them as not
# run and exits 1, as it should, so the end-to-end test needs both.
if(TARGET rlsf AND RLSF_WITH_NLOPT AND RLSF_WITH_IPOPT)
  add_test(NAME theory_checks_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
                                          $<TARGET_FILE:rlsf>)
  set_tests_properties(theory_checks_cli PROPERTIES TIMEOUT 300 LABELS theory)
endif()
