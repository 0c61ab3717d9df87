# The MLP core's benchmarks (issue 5 item 9, issue 6 item 7 (b) and (c)): one JSON object on stdout.
# OpenBLAS is linked by its full path (installing Ceres makes ATLAS the system BLAS alternative);
# without it the program still builds and runs the library's own variants.
find_library(RLSF_OPENBLAS_LIBRARY NAMES openblas
             PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib64/openblas-pthread
             NO_DEFAULT_PATH)
find_path(RLSF_OPENBLAS_INCLUDE_DIR cblas.h
          PATHS /usr/include/x86_64-linux-gnu/openblas-pthread /usr/include/openblas
          NO_DEFAULT_PATH)

add_executable(mlp_bench mlp_bench.cpp)
target_link_libraries(mlp_bench PRIVATE rlsf_core rlsf_warnings nlohmann_json::nlohmann_json
                                        ${CMAKE_DL_LIBS})
if(RLSF_OPENBLAS_LIBRARY AND RLSF_OPENBLAS_INCLUDE_DIR)
  target_compile_definitions(mlp_bench PRIVATE RLSF_BENCH_OPENBLAS=1)
  target_include_directories(mlp_bench SYSTEM PRIVATE ${RLSF_OPENBLAS_INCLUDE_DIR})
  target_link_libraries(mlp_bench PRIVATE ${RLSF_OPENBLAS_LIBRARY})
else()
  message(STATUS "bench/mlp: OpenBLAS not found, mlp_bench runs without its OpenBLAS variants")
endif()

# Eigen's own OpenMP threads on the same cases, for comparison: a separate program without
# rlsf_core, since Eigen's product templates built with and without -fopenmp must not be linked
# into one binary.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  add_executable(mlp_bench_eigen_openmp eigen_openmp_bench.cpp)
  target_include_directories(mlp_bench_eigen_openmp PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(mlp_bench_eigen_openmp PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX
                                                       nlohmann_json::nlohmann_json rlsf_warnings)
endif()
