# rlsf_envs: the interface, the registry, the vector env and the classic tasks; each engine's tasks
# come from its own library (envs/mujoco: rlsf_envs_mujoco), linked in when the engine is on.
rlsf_add_library(rlsf_envs
  SOURCES environment.cpp registry.cpp vector_env.cpp classic/pendulum.cpp driver/driver.cpp
  DEPS rlsf_core)

# The navigation tasks' lidar and layouts (envs/navigation) serve both engines' versions.
add_subdirectory(navigation)

# RLSF_HAVE_MUJOCO is public so that tests and benchmarks know which tasks this build has.
if(RLSF_WITH_MUJOCO)
  add_subdirectory(mujoco)
  target_link_libraries(rlsf_envs PUBLIC rlsf_envs_mujoco)
  target_compile_definitions(rlsf_envs PUBLIC RLSF_HAVE_MUJOCO=1)
else()
  target_compile_definitions(rlsf_envs PUBLIC RLSF_HAVE_MUJOCO=0)
endif()
if(RLSF_WITH_BOX2D)
  add_subdirectory(box2d)
  target_link_libraries(rlsf_envs PUBLIC rlsf_envs_box2d)
  target_compile_definitions(rlsf_envs PUBLIC RLSF_HAVE_BOX2D=1)
else()
  target_compile_definitions(rlsf_envs PUBLIC RLSF_HAVE_BOX2D=0)
endif()
