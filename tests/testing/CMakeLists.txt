# Header-only fixtures shared by the tests of every module.
add_library(rlsf_testing INTERFACE)
target_include_directories(rlsf_testing INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(rlsf_testing INTERFACE Eigen3::Eigen)
