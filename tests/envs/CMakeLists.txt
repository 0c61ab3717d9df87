# The environment tests (label "envs": ctest -L envs). The thread pool's test lives here beside its
# main user, the vector env.
rlsf_add_test(core_thread_pool_test SOURCES thread_pool_test.cpp DEPS rlsf_core LABELS envs)
rlsf_add_test(envs_pendulum_test SOURCES pendulum_test.cpp DEPS rlsf_envs LABELS envs)
rlsf_add_test(envs_vector_env_test SOURCES vector_env_test.cpp DEPS rlsf_envs LABELS envs)
rlsf_add_test(envs_registry_test SOURCES registry_test.cpp DEPS rlsf_envs LABELS envs)
rlsf_add_test(envs_environment_test SOURCES environment_test.cpp DEPS rlsf_envs LABELS envs)

# The command line: output on success, and on bad input a non-zero exit with a message naming the
# flag, the value and what was expected.
if(TARGET rlsf)
  set(check_cli ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.sh)
  function(rlsf_cli_test name expect pattern)
    add_test(NAME envs_cli_${name} COMMAND sh ${check_cli} ${expect} ${pattern} $<TARGET_FILE:rlsf>
                                           ${ARGN})
    set_tests_properties(envs_cli_${name} PROPERTIES LABELS envs TIMEOUT 60)
  endfunction()
  rlsf_cli_test(envs_json ok "\"pendulum_constrained\"" envs --json)
  if(RLSF_WITH_MUJOCO OR RLSF_WITH_BOX2D)
    rlsf_cli_test(envs_json_parts ok "\"hazards_lidar\"" envs --json)
  endif()
  rlsf_cli_test(envs_table ok "1\\[|th'| > 5 rad/s\\]" envs)
  rlsf_cli_test(rollout_json ok "\"violation_rate\"" rollout --env pendulum_constrained
                --episodes 4 --seed 3 --policy random --envs 2 --threads 2 --json)
  rlsf_cli_test(rollout_text ok "mean_return" rollout --env pendulum --episodes 1 --policy zero)
  rlsf_cli_test(unknown_env fail "--env: got 'nope', expected one of: pendulum, pendulum_constrained"
                rollout --env nope --episodes 2 --policy zero)
  rlsf_cli_test(zero_episodes fail "--episodes: got '0', expected a positive" rollout --env pendulum
                --episodes 0 --policy zero)
  rlsf_cli_test(unknown_policy fail "--policy: got 'greedy', expected random or zero" rollout
                --env pendulum --episodes 2 --policy greedy)
  rlsf_cli_test(too_many_envs fail "--envs: got '3', expected an integer in \\[1, --episodes = 2\\]"
                rollout --env pendulum --episodes 2 --policy zero --envs 3)
  rlsf_cli_test(negative_seed fail "--seed" rollout --env pendulum --episodes 2 --policy zero
                --seed -1)
  rlsf_cli_test(zero_threads fail "--threads: got '0'" rollout --env pendulum --episodes 2
                --policy zero --threads 0)
endif()

if(RLSF_WITH_MUJOCO AND TARGET rlsf_envs_mujoco)
  add_subdirectory(mujoco)
endif()

# The navigation tasks' shared lidar and layouts need no engine either.
add_subdirectory(navigation)

# The Driver tasks need no engine; the Box2D tasks need Box2D; rlsf render needs the binary.
add_subdirectory(driver)
if(RLSF_WITH_BOX2D AND TARGET rlsf_envs_box2d)
  add_subdirectory(box2d)
endif()
if(TARGET rlsf)
  add_subdirectory(render)
endif()
