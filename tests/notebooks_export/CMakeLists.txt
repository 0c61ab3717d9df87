# Tests of notebooks_export/ (label "export"): the readers on fake run and sweep folders written by
# the tests (fake_runs.h), the plan, the PNG charts (decoded again with cairo), the notebook's JSON
# and the export's all-or-nothing writes; then `rlsf export` end to end on a real run, with the
# notebook executed by jupyter nbconvert.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
foreach(name run_data plan plot notebook export)
  rlsf_add_test(notebooks_export_${name}_test SOURCES ${name}_test.cpp
                DEPS rlsf_notebooks_export nlohmann_json::nlohmann_json PkgConfig::CAIRO LABELS export)
endforeach()

if(TARGET rlsf)
  add_test(NAME notebooks_export_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_cli_test.sh
                                             $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR})
  set_tests_properties(notebooks_export_cli PROPERTIES TIMEOUT 180 LABELS export SKIP_RETURN_CODE 77)
endif()
