add_executable(cost_learning_bench cost_learning_bench.cpp)
target_link_libraries(cost_learning_bench PRIVATE rlsf_cost_learning nlohmann_json::nlohmann_json
                                                  rlsf_warnings)
