# The labelling page's round trips (needs cpp-httplib: RLSF_WITH_WEB).
if(RLSF_WITH_WEB)
  add_executable(label_bench label_bench.cpp)
  target_link_libraries(label_bench PRIVATE rlsf_web_server rlsf_cost_learning rlsf_envs
                                            PkgConfig::HTTPLIB Threads::Threads
                                            fmt::fmt rlsf_warnings)
  target_include_directories(label_bench PRIVATE ${PROJECT_SOURCE_DIR})
endif()
