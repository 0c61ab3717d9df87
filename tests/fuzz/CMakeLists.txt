# The readers' fuzz targets (targets.h). In the normal build: corpus_test replays the seed corpora
# and the regression inputs through them. With -DRLSF_FUZZ=ON and clang (`make fuzz`, build-fuzz/):
# one libFuzzer executable a target, run by scripts/run_fuzz.sh.
# The label server's target needs cpp-httplib (RLSF_WITH_WEB).
set(rlsf_fuzz_deps rlsf_algorithms rlsf_cost_learning rlsf_notebooks_export rlsf_web)
set(rlsf_fuzz_names config_fuzz feedback_csv_fuzz label_file_fuzz label_queue_fuzz model_file_fuzz
    checkpoint_fuzz run_folder_fuzz replay_file_fuzz)
set(rlsf_fuzz_definitions RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(RLSF_WITH_WEB)
  list(APPEND rlsf_fuzz_deps rlsf_web_server)
  list(APPEND rlsf_fuzz_names label_server_fuzz)
  list(APPEND rlsf_fuzz_definitions RLSF_FUZZ_LABEL_SERVER)
endif()
if(BUILD_TESTING)
  rlsf_add_test(fuzz_corpus_test SOURCES corpus_test.cpp DEPS ${rlsf_fuzz_deps})
  target_compile_definitions(fuzz_corpus_test PRIVATE ${rlsf_fuzz_definitions})
endif()
if(RLSF_FUZZ)
  set(rlsf_fuzz_targets)
  foreach(name ${rlsf_fuzz_names})
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${rlsf_fuzz_deps})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE ${rlsf_fuzz_definitions})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND rlsf_fuzz_targets ${name})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${rlsf_fuzz_targets})
endif()
