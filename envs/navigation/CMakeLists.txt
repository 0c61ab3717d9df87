# The engine-neutral parts of the navigation tasks (Safety-Gymnasium's pseudo-lidar and layout
# sampler), shared by the MuJoCo tasks (envs/mujoco) and the Box2D ones (envs/box2d).
rlsf_add_library(rlsf_envs_navigation
  SOURCES lidar.cpp layout.cpp scene.cpp
  DEPS rlsf_core)
