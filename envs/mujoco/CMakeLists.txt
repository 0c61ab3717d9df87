# MuJoCo 2.2 tasks: our own MJCF models in models/, found from any working directory through the
# compiled-in absolute path (overridable at run time with $RLSF_MODEL_DIR).
rlsf_add_library(rlsf_envs_mujoco
  SOURCES mujoco_env.cpp robot.cpp circle.cpp navigation.cpp locomotion.cpp biased_pendulum.cpp tasks.cpp
  DEPS rlsf_core rlsf_envs_navigation MuJoCo::mujoco)
target_compile_definitions(rlsf_envs_mujoco
  PRIVATE RLSF_MUJOCO_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
