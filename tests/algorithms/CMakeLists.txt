# Tests of algorithms/: the resumable env slots, the configuration, bit-exact resume, and the
# learning tests on the configs/ files (labelled "learning": about 20 s of CPU on one core).
set(rlsf_alg_test_defs RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rlsf_add_test(algorithms_env_slots_test SOURCES env_slots_test.cpp DEPS rlsf_algorithms)
rlsf_add_test(algorithms_train_config_test SOURCES train_config_test.cpp DEPS rlsf_algorithms)
rlsf_add_test(algorithms_resume_test SOURCES resume_test.cpp DEPS rlsf_algorithms)
rlsf_add_test(algorithms_rlsf_test SOURCES rlsf_test.cpp DEPS rlsf_algorithms LABELS learning)
rlsf_add_test(algorithms_random_policy_test SOURCES random_policy_test.cpp DEPS rlsf_algorithms)
rlsf_add_test(algorithms_good_bad_test SOURCES good_bad_test.cpp DEPS rlsf_algorithms
              LABELS learning)
rlsf_add_test(algorithms_learning_test SOURCES learning_test.cpp
              DEPS rlsf_algorithms nlohmann_json::nlohmann_json LABELS learning)
rlsf_add_test(algorithms_numeric_fault_test SOURCES numeric_fault_test.cpp DEPS rlsf_algorithms)
rlsf_add_test(algorithms_behaviour_digest_test SOURCES behaviour_digest_test.cpp
              DEPS rlsf_algorithms)
foreach(test algorithms_train_config_test algorithms_resume_test algorithms_learning_test
             algorithms_rlsf_test algorithms_random_policy_test algorithms_good_bad_test
             algorithms_numeric_fault_test algorithms_behaviour_digest_test)
  target_compile_definitions(${test} PRIVATE ${rlsf_alg_test_defs})
endforeach()

# rlsf train / rlsf eval end to end: refusals, Ctrl-C (SIGINT) checkpoint and bit-exact resume,
# evaluation (needs python3 for the JSON and CSV checks).
if(TARGET rlsf)
  add_test(NAME algorithms_train_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_cli_test.sh
                                             $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR})
  set_tests_properties(algorithms_train_cli PROPERTIES TIMEOUT 300)
endif()

# A person's labels through the files of feedback.evaluator=file, in a run.
if(TARGET rlsf)
  add_test(NAME algorithms_file_feedback_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/file_feedback_cli_test.sh $<TARGET_FILE:rlsf>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(algorithms_file_feedback_cli PROPERTIES TIMEOUT 120)
  add_test(NAME algorithms_run_lock_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_lock_cli_test.sh $<TARGET_FILE:rlsf>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(algorithms_run_lock_cli PROPERTIES TIMEOUT 120)
endif()

# RLSF through the command line on point_circle (MuJoCo): metrics, queries.csv, eval, cost-map.
if(TARGET rlsf AND RLSF_WITH_MUJOCO)
  add_test(NAME algorithms_rlsf_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/rlsf_cli_test.sh
                                            $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR})
  set_tests_properties(algorithms_rlsf_cli PROPERTIES TIMEOUT 300)
endif()

# Kill -9 at random moments, resume, compare with an uninterrupted run (scripts/kill_soak.sh; the
# soak itself is N = 50, this is its short form).
if(TARGET rlsf)
  add_test(NAME algorithms_kill_soak_short
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/kill_soak.sh 6 $<TARGET_FILE:rlsf>)
  set_tests_properties(algorithms_kill_soak_short PROPERTIES TIMEOUT 300 LABELS learning)
endif()
