# The readers' fuzz targets (targets.h). In the normal build: corpus_test replays the seed corpora
# and the regression inputs through them. With -DRLSF_FUZZ=ON and clang (`make fuzz`, build-fuzz/):
# one libFuzzer executable a target, run by scripts/run_fuzz.sh.
set(rlsf_fuzz_deps rlsf_algorithms rlsf_cost_learning rlsf_notebooks_export rlsf_web)
if(BUILD_TESTING)
  rlsf_add_test(fuzz_corpus_test SOURCES corpus_test.cpp DEPS ${rlsf_fuzz_deps})
  target_compile_definitions(fuzz_corpus_test PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(RLSF_FUZZ)
  set(rlsf_fuzz_targets)
  foreach(name config_fuzz feedback_csv_fuzz label_file_fuzz label_queue_fuzz model_file_fuzz
               checkpoint_fuzz run_folder_fuzz)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${rlsf_fuzz_deps})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND rlsf_fuzz_targets ${name})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${rlsf_fuzz_targets})
endif()
