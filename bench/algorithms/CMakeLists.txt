# ppo_pendulum_bench: PPO on pendulum with RLtools' published setting (configs/pendulum_ppo.yaml),
# wall time and final return of a few seeded runs, as JSON on stdout.
add_executable(ppo_pendulum_bench ppo_pendulum_bench.cpp)
target_compile_definitions(ppo_pendulum_bench PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(ppo_pendulum_bench PRIVATE rlsf_algorithms nlohmann_json::nlohmann_json
                                                 rlsf_warnings)

# rlsf_bench: the whole RLSF loop on point_circle (configs/point_circle_rlsf.yaml): env steps per
# second, the share of each part, the wall time to the final return, as JSON on stdout.
add_executable(rlsf_bench rlsf_bench.cpp)
target_compile_definitions(rlsf_bench PRIVATE RLSF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(rlsf_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rlsf_bench PRIVATE rlsf_algorithms nlohmann_json::nlohmann_json rlsf_warnings)
