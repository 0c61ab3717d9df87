# The sweep module's parts (label "sweep"): spec expansion, run-folder states, results tables.
rlsf_add_test(experiments_sweep_spec_test SOURCES sweep_spec_test.cpp DEPS rlsf_experiments
              LABELS sweep)
rlsf_add_test(experiments_run_state_test SOURCES run_state_test.cpp DEPS rlsf_experiments
              LABELS sweep)
rlsf_add_test(experiments_results_test SOURCES results_test.cpp DEPS rlsf_experiments LABELS sweep)
foreach(test experiments_sweep_spec_test experiments_run_state_test experiments_results_test)
  target_compile_definitions(${test} PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
rlsf_add_test(experiments_paper_table_test SOURCES paper_table_test.cpp DEPS rlsf_experiments
              LABELS sweep)
