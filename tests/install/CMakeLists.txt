# The installed tree: cmake --install, then find_package(rlsf) from a downstream project.
if(TARGET rlsf)
  add_test(NAME install_downstream
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                        ${PROJECT_SOURCE_DIR} "${Python_EXECUTABLE}" "${CMAKE_CXX_FLAGS}"
                        "${CMAKE_EXE_LINKER_FLAGS}")
  set_tests_properties(install_downstream PROPERTIES TIMEOUT 600 LABELS install)
endif()
