add_executable(rlsf main.cpp solvers_commands.cpp envs_commands.cpp cost_commands.cpp train_commands.cpp render_commands.cpp
               theory_commands.cpp sweep_commands.cpp)
# build/rlsf, whatever the folder layout below.
set_target_properties(rlsf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(rlsf PRIVATE rlsf_solvers rlsf_envs rlsf_cost_learning rlsf_algorithms rlsf_experiments rlsf_render rlsf_theory_checks CLI11::CLI11 nlohmann_json::nlohmann_json
                                   fmt::fmt yaml-cpp rlsf_warnings)
# rlsf export: notebooks and PNG plots of run and sweep folders (notebooks_export/).
target_sources(rlsf PRIVATE export_commands.cpp)
target_link_libraries(rlsf PRIVATE rlsf_notebooks_export)
# rlsf label: the labelling page (web/); without cpp-httplib the command says it is not built.
target_sources(rlsf PRIVATE label_commands.cpp)
if(RLSF_WITH_WEB)
  target_link_libraries(rlsf PRIVATE rlsf_web_server)
  set_source_files_properties(label_commands.cpp PROPERTIES COMPILE_DEFINITIONS RLSF_HAVE_WEB=1)
else()
  set_source_files_properties(label_commands.cpp PROPERTIES COMPILE_DEFINITIONS RLSF_HAVE_WEB=0)
endif()
# rlsf --version: the version and the options this binary was built with.
set(rlsf_build_options "build ${CMAKE_BUILD_TYPE}, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
foreach(option RLSF_WITH_CERES RLSF_WITH_NLOPT RLSF_WITH_IPOPT RLSF_WITH_MUJOCO RLSF_WITH_BOX2D
               RLSF_WITH_MPI RLSF_WITH_WEB RLSF_NATIVE)
  string(APPEND rlsf_build_options ", ${option}=$<IF:$<BOOL:${${option}}>,ON,OFF>")
endforeach()
target_compile_definitions(rlsf PRIVATE RLSF_VERSION="${PROJECT_VERSION}"
                                        RLSF_BUILD_OPTIONS="${rlsf_build_options}")
