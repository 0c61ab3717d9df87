# rlsf_experiments: sweeps (grid expansion, resumable run folders, child-process scheduling, MPI
# ranks, results tables), on top of the algorithms.
rlsf_add_library(rlsf_experiments
  SOURCES sweep_file.cpp sweep_spec.cpp run_state.cpp ranks.cpp scheduler.cpp results.cpp paper_table.cpp sweep.cpp
  DEPS rlsf_algorithms rlsf_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt yaml-cpp)
# rlsf sweep --mpi: the ranks share the runs (RLSF_WITH_MPI, see the README's Sweeps section).
if(RLSF_WITH_MPI)
  target_link_libraries(rlsf_experiments PRIVATE MPI::MPI_CXX)
  target_compile_definitions(rlsf_experiments PRIVATE RLSF_HAVE_MPI)
endif()
