# Tests of the engine-neutral navigation parts (envs/navigation), one file a source file (label
# "envs").
rlsf_add_test(envs_navigation_test
  SOURCES lidar_test.cpp layout_test.cpp scene_test.cpp
  DEPS rlsf_envs_navigation
  LABELS envs)
