# Tests of the Driver tasks (envs/driver), label "envs".
rlsf_add_test(envs_driver_test SOURCES driver_test.cpp DEPS rlsf_envs LABELS envs)
