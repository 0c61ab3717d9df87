# One folder a module, mirroring the source tree; each adds its tests with rlsf_add_test().
foreach(module testing core solvers envs cost_learning policy render web algorithms experiments
               theory_checks notebooks_export apps python install fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
