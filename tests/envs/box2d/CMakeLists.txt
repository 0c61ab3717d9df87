# Tests of the Box2D tasks (envs/box2d), one file a source file (label "envs"); the MuJoCo tests'
# operator-new counter shows that Step allocates nothing.
rlsf_add_test(envs_box2d_test
  SOURCES robots_test.cpp navigation_test.cpp tasks_test.cpp
          ${PROJECT_SOURCE_DIR}/tests/envs/mujoco/allocation_counter.cpp
  DEPS rlsf_envs
  LABELS envs)
