# cmake --install build --prefix P: the headers (P/include/rlsf/<module>/...), the module libraries
# (P/lib), the rlsf CLI (P/bin), the MuJoCo models (P/share/rlsf/models), the Python package
# (P/lib/python3/dist-packages/rlsf) and the CMake package P/lib/cmake/rlsf, so that a downstream
# project does
#
#   find_package(rlsf REQUIRED)
#   target_link_libraries(app PRIVATE rlsf::rlsf)      # or rlsf::envs, rlsf::cost_learning, ...
#
# Included once every target exists.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(rlsf_libraries GLOBAL PROPERTY RLSF_INSTALLED_LIBRARIES)
# rlsf::rlsf: every module library.
add_library(rlsf_all INTERFACE)
target_link_libraries(rlsf_all INTERFACE ${rlsf_libraries})
set_target_properties(rlsf_all PROPERTIES EXPORT_NAME rlsf)
add_library(rlsf::rlsf ALIAS rlsf_all)

install(TARGETS ${rlsf_libraries} rlsf_warnings rlsf_all EXPORT rlsfTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rlsf)
foreach(module core solvers envs cost_learning policy render web algorithms experiments
               theory_checks notebooks_export)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rlsf
          FILES_MATCHING PATTERN "*.h")
endforeach()
if(TARGET rlsf)
  install(TARGETS rlsf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
if(RLSF_WITH_MUJOCO)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/envs/mujoco/models
          DESTINATION ${CMAKE_INSTALL_DATADIR}/rlsf)
endif()
if(RLSF_WITH_PYTHON)
  set(RLSF_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
      "Where the Python package goes, relative to the prefix (Debian's layout)")
  install(TARGETS _rlsf LIBRARY DESTINATION ${RLSF_PYTHON_INSTALL_DIR}/rlsf)
  install(FILES ${PROJECT_SOURCE_DIR}/python/rlsf/__init__.py
          DESTINATION ${RLSF_PYTHON_INSTALL_DIR}/rlsf)
endif()

set(rlsf_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rlsf)
install(EXPORT rlsfTargets NAMESPACE rlsf:: DESTINATION ${rlsf_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rlsfConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rlsfConfig.cmake
                              INSTALL_DESTINATION ${rlsf_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rlsfConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rlsfConfig.cmake ${PROJECT_BINARY_DIR}/rlsfConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindIpopt.cmake ${PROJECT_SOURCE_DIR}/cmake/FindMuJoCo.cmake
        DESTINATION ${rlsf_cmake_dir})
