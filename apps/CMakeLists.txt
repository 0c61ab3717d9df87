add_executable(rlsf main.cpp solvers_commands.cpp envs_commands.cpp cost_commands.cpp train_commands.cpp render_commands.cpp
               theory_commands.cpp sweep_commands.cpp)
# build/rlsf, whatever the folder layout below.
set_target_properties(rlsf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(rlsf PRIVATE rlsf_solvers rlsf_envs rlsf_cost_learning rlsf_algorithms rlsf_experiments rlsf_theory_checks CLI11::CLI11 nlohmann_json::nlohmann_json
                                   fmt::fmt yaml-cpp rlsf_warnings)
# rlsf render draws with cairo (Debian's libcairo2-dev, found through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(rlsf PRIVATE PkgConfig::CAIRO)
# rlsf export: notebooks and PNG plots of run and sweep folders (notebooks_export/).
target_sources(rlsf PRIVATE export_commands.cpp)
target_link_libraries(rlsf PRIVATE rlsf_notebooks_export)
