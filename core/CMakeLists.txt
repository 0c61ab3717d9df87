rlsf_add_library(rlsf_core
  SOURCES check.cpp error.cpp random.cpp
  DEPS Eigen3::Eigen Threads::Threads)
