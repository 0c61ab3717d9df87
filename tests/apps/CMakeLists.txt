# rlsf sweep end to end (bash and python3): a 2 x 2 grid x 2 seeds, resuming after SIGINT and
# SIGKILL, a failing run, refusals, a sweep file; with MPI, the same sweep on two ranks.
if(TARGET rlsf)
  set(rlsf_with_mpi $<BOOL:${RLSF_WITH_MPI}>)
  add_test(NAME apps_sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.sh
                                       $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR} ${rlsf_with_mpi})
  set_tests_properties(apps_sweep_cli PROPERTIES TIMEOUT 300 LABELS sweep)
  if(RLSF_WITH_MPI)
    add_test(NAME apps_sweep_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.sh
                                         $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR} 1 ${MPIEXEC_EXECUTABLE})
    set_tests_properties(apps_sweep_mpi PROPERTIES TIMEOUT 300 LABELS sweep)
    # Under AddressSanitizer (make sanitize) OpenMPI's plugins report leaks from modules they have
    # unloaded (no symbol to suppress them by): this test checks memory errors, not leaks.
    if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
      set_property(TEST apps_sweep_mpi APPEND PROPERTY ENVIRONMENT
                   "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
  endif()
endif()

# A sweep of named experiments with references between them and the paper table.
if(TARGET rlsf)
  add_test(NAME apps_sweep_experiments
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_experiments_test.sh $<TARGET_FILE:rlsf>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(apps_sweep_experiments PROPERTIES TIMEOUT 300 LABELS sweep)
endif()

# Every sweep file of configs/sweeps resolves in every cell (a dry run builds each cell's loop).
if(TARGET rlsf)
  add_test(NAME apps_sweep_configs
           COMMAND bash -c "set -e; for f in \"$1\"/configs/sweeps/*.yaml; do \
                            out=$(mktemp -d)/sweep; \"$0\" sweep --config \"$f\" --out \"$out\" \
                            --dry-run > /dev/null; test ! -e \"$out\"; done"
                   $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR})
  set_tests_properties(apps_sweep_configs PROPERTIES TIMEOUT 120 LABELS sweep)
endif()

# rlsf --version names the version and the build's options.
if(TARGET rlsf)
  add_test(NAME apps_version
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/envs/check_cli.sh ok
                   "rlsf ${PROJECT_VERSION} (build .*RLSF_WITH_MUJOCO=" $<TARGET_FILE:rlsf> --version)
  set_tests_properties(apps_version PROPERTIES TIMEOUT 30)
endif()

# A sweep killed with its runs by SIGKILL at random moments and restarted: every run finished
# once, equal to the uninterrupted sweep's (scripts/sweep_kill_soak.sh; the soak itself is N = 50,
# this is its short form).
if(TARGET rlsf)
  add_test(NAME apps_sweep_kill_soak_short
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/sweep_kill_soak.sh 3 $<TARGET_FILE:rlsf>)
  # 25 s in the normal build; under AddressSanitizer (make sanitize) its sweep runs 15x slower.
  set_tests_properties(apps_sweep_kill_soak_short PROPERTIES TIMEOUT 1200 LABELS sweep)
endif()
