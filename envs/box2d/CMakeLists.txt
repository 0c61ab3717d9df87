# Box2D 2.4 tasks (Goal, Push at level 1): top-down worlds built in code, no model files.
rlsf_add_library(rlsf_envs_box2d
  SOURCES robots.cpp navigation.cpp tasks.cpp
  DEPS rlsf_core rlsf_envs_navigation box2d::box2d)
