# envs_bench: env steps per second of every task (single state, vector env on 1 and 2 threads, and
# for MuJoCo tasks the bare mj_step rate), as JSON on stdout.
add_executable(envs_bench envs_bench.cpp)
target_link_libraries(envs_bench PRIVATE rlsf_envs CLI11::CLI11 nlohmann_json::nlohmann_json
                                         rlsf_warnings)

# pool_bench: the thread pool's hand-off overhead per ParallelFor call, as JSON on stdout.
add_executable(pool_bench pool_bench.cpp)
target_link_libraries(pool_bench PRIVATE rlsf_core nlohmann_json::nlohmann_json rlsf_warnings)
