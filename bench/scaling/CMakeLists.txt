# scaling_bench: how the RLSF loop's parts scale: the classifier fit against the states in D_g
# and D_b, novelty scoring against the states counted, env steps per second of the whole loop
# against env.num_envs on point_circle, the feedback buffers' memory against their raw size; JSON
# on stdout (scripts/plot_scaling.py plots it).
add_executable(scaling_bench scaling_bench.cpp)
target_compile_definitions(scaling_bench PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(scaling_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scaling_bench PRIVATE rlsf_algorithms nlohmann_json::nlohmann_json
                                            rlsf_warnings)
