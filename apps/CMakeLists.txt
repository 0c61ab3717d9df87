add_executable(rlsf main.cpp solvers_commands.cpp envs_commands.cpp cost_commands.cpp)
# build/rlsf, whatever the folder layout below.
set_target_properties(rlsf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(rlsf PRIVATE rlsf_solvers rlsf_envs rlsf_cost_learning CLI11::CLI11 nlohmann_json::nlohmann_json
                                   fmt::fmt rlsf_warnings)
