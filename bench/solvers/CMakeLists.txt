add_executable(solvers_logistic_bench logistic_bench.cpp)
target_link_libraries(solvers_logistic_bench PRIVATE rlsf_solvers nlohmann_json::nlohmann_json
                                                     rlsf_warnings)
