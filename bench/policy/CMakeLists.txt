# The policy module's benchmarks (issue 6 item 7 (b) and (c), and the squash choice for Pendulum):
# one JSON object on stdout each. OpenBLAS is linked by its full path for the GEMM peak
# (installing Ceres makes ATLAS the system BLAS alternative); without it the peak is Eigen's only.
find_library(RLSF_POLICY_OPENBLAS_LIBRARY NAMES openblas
             PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib64/openblas-pthread
             NO_DEFAULT_PATH)
find_path(RLSF_POLICY_OPENBLAS_INCLUDE_DIR cblas.h
          PATHS /usr/include/x86_64-linux-gnu/openblas-pthread /usr/include/openblas
          NO_DEFAULT_PATH)

add_executable(policy_bench policy_bench.cpp)
target_link_libraries(policy_bench PRIVATE rlsf_policy rlsf_warnings nlohmann_json::nlohmann_json)
target_include_directories(policy_bench PRIVATE ${PROJECT_SOURCE_DIR})  # bench/common/machine_peak.h
if(RLSF_POLICY_OPENBLAS_LIBRARY AND RLSF_POLICY_OPENBLAS_INCLUDE_DIR)
  target_compile_definitions(policy_bench PRIVATE RLSF_BENCH_OPENBLAS=1)
  target_include_directories(policy_bench SYSTEM PRIVATE ${RLSF_POLICY_OPENBLAS_INCLUDE_DIR})
  target_link_libraries(policy_bench PRIVATE ${RLSF_POLICY_OPENBLAS_LIBRARY})
endif()

add_executable(pendulum_squash pendulum_squash.cpp)
target_link_libraries(pendulum_squash PRIVATE rlsf_policy rlsf_envs rlsf_warnings
                                              nlohmann_json::nlohmann_json)
