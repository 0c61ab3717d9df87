rlsf_add_test(core_error_test SOURCES error_test.cpp DEPS rlsf_core)
rlsf_add_test(core_random_test SOURCES random_test.cpp DEPS rlsf_core)
rlsf_add_test(core_check_test SOURCES check_test.cpp DEPS rlsf_core)
rlsf_add_test(core_mlp_test SOURCES mlp_test.cpp DEPS rlsf_core)
