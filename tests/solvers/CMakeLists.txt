rlsf_add_test(solvers_conformance_test SOURCES conformance_test.cpp DEPS rlsf_solvers)
rlsf_add_test(solvers_registry_test SOURCES registry_test.cpp DEPS rlsf_solvers)
rlsf_add_test(solvers_adam_test SOURCES adam_test.cpp DEPS rlsf_solvers)
rlsf_add_test(solvers_kkt_test SOURCES kkt_test.cpp DEPS rlsf_solvers)
rlsf_add_test(solvers_example_problems_test SOURCES example_problems_test.cpp
              DEPS rlsf_solvers rlsf_testing)
# The default build has every backend: then the registry test also asserts that all are available.
if(RLSF_WITH_CERES AND RLSF_WITH_NLOPT AND RLSF_WITH_IPOPT)
  target_compile_definitions(solvers_registry_test PRIVATE RLSF_EXPECT_ALL_BACKENDS=1)
endif()
