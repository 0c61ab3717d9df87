rlsf_add_test(cost_learning_feedback_test SOURCES feedback_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_losses_test SOURCES losses_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_cost_model_test SOURCES cost_model_test.cpp
              DEPS rlsf_cost_learning rlsf_testing)
rlsf_add_test(cost_learning_fitter_test SOURCES fitter_test.cpp DEPS rlsf_cost_learning)
# evaluators, buffers, novelty and selectors:
rlsf_add_test(cost_learning_evaluators_test SOURCES evaluators_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_overestimation_test SOURCES overestimation_test.cpp
              DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_buffers_test SOURCES buffers_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_novelty_test SOURCES novelty_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_selectors_test SOURCES selectors_test.cpp DEPS rlsf_cost_learning)
rlsf_add_test(cost_learning_replay_file_test SOURCES replay_file_test.cpp DEPS rlsf_cost_learning)

# The command line, end to end (needs python3 for the JSON checks; installed with the notebooks'
# packages).
if(TARGET rlsf)
  add_test(NAME cost_learning_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
                                          $<TARGET_FILE:rlsf>)
  set_tests_properties(cost_learning_cli PROPERTIES TIMEOUT 600)
endif()
rlsf_add_test(cost_learning_density_ratio_test SOURCES density_ratio_test.cpp
              DEPS rlsf_cost_learning rlsf_testing)
