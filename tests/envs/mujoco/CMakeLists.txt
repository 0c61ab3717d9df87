# Tests of the MuJoCo 2.2 tasks (envs/mujoco), one file a source file (label "envs").
rlsf_add_test(envs_mujoco_test
  SOURCES mujoco_env_test.cpp circle_test.cpp navigation_test.cpp robot_test.cpp locomotion_test.cpp biased_pendulum_test.cpp
          tasks_test.cpp allocation_counter.cpp
  DEPS rlsf_envs_mujoco
  LABELS envs)
target_compile_definitions(envs_mujoco_test
  PRIVATE RLSF_TEST_MODEL_DIR="${PROJECT_SOURCE_DIR}/envs/mujoco/models")
