rlsf_add_library(rlsf_core
  SOURCES check.cpp error.cpp random.cpp io.cpp thread_pool.cpp split_balancer.cpp mlp.cpp
          mlp_kernels.cpp config.cpp progress.cpp run_dir.cpp
  DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS yaml-cpp)
