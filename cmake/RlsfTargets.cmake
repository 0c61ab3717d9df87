# Helpers shared by every folder's CMakeLists.txt.

# Warnings as errors for our own code only (never for third-party headers, which come in as SYSTEM).
# -Wno-maybe-uninitialized -Wno-array-bounds: GCC 12 reports false positives inside its own
# avx512fintrin.h (masked loads of small fixed-size vectors) when
# Eigen's AVX-512 kernels are inlined into our code (-march=native on AVX-512 machines).
# -Wno-restrict: GCC 12's false positive on std::string concatenation (GCC bug 105651).
add_library(rlsf_warnings INTERFACE)
set_target_properties(rlsf_warnings PROPERTIES EXPORT_NAME warnings)
target_compile_options(rlsf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                               -Wno-psabi -Wno-maybe-uninitialized -Wno-array-bounds -Wno-restrict
                                               $<$<BOOL:${RLSF_WERROR}>:-Werror>)

# rlsf_add_library(NAME SOURCES ... DEPS ...): one library target per module. Each is installed
# and exported as rlsf::<NAME without rlsf_> (cmake/RlsfInstall.cmake), its headers under
# include/rlsf/ as in the source tree.
function(rlsf_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:include/rlsf>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE rlsf_warnings ${ARG_PRIVATE_DEPS})
  string(REGEX REPLACE "^rlsf_" "" export_name ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name})
  add_library(rlsf::${export_name} ALIAS ${name})
  set_property(GLOBAL APPEND PROPERTY RLSF_INSTALLED_LIBRARIES ${name})
endfunction()

# rlsf_add_test(NAME SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary, its tests run by ctest.
function(rlsf_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} rlsf_warnings GTest::gtest GTest::gtest_main)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# The module graph of DESIGN.md: which modules each module's libraries may link (dependencies point
# one way: core <- solvers <- cost_learning, policy; envs <- core; algorithms on top; experiments
# <- algorithms; theory_checks <- cost_learning; render <- envs; notebooks_export <- render). A
# library belongs to the module its name starts with (rlsf_envs_mujoco is envs).
# rlsf_check_module_graph() fails the configure step when a library links what the graph does not
# allow; call it once all targets exist.
set(rlsf_module_graph
    "core:"
    "solvers:core"
    "envs:core"
    "cost_learning:solvers,core"
    "policy:solvers,core"
    "algorithms:cost_learning,policy,envs,solvers,core"
    "experiments:algorithms,cost_learning,policy,envs,solvers,core"
    "theory_checks:cost_learning,solvers,core"
    "render:envs,cost_learning,solvers,core"
    "labelling:render,cost_learning,envs,solvers,core"
    "web:render,cost_learning,envs,solvers,core"
    "notebooks_export:render,envs,cost_learning,solvers,core")

# The module of library `target` (rlsf_<module>[_...]) into `out`, or "" for none.
function(rlsf_module_of target out)
  set(best "")
  set(best_length 0)
  foreach(entry ${rlsf_module_graph})
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 module)
    string(LENGTH "${module}" length)
    if((target STREQUAL "rlsf_${module}" OR target MATCHES "^rlsf_${module}_")
       AND length GREATER best_length)
      set(best "${module}")
      set(best_length ${length})
    endif()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

function(rlsf_check_module_graph)
  set(all_targets "")
  foreach(dir ${PROJECT_SOURCE_DIR} core solvers envs envs/mujoco envs/box2d envs/navigation
              cost_learning policy algorithms experiments theory_checks render labelling web
              notebooks_export)
    if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      get_property(dir_targets DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} PROPERTY BUILDSYSTEM_TARGETS)
      list(APPEND all_targets ${dir_targets})
    endif()
  endforeach()
  foreach(target ${all_targets})
    rlsf_module_of(${target} module)
    if(module STREQUAL "")
      continue()
    endif()
    foreach(entry ${rlsf_module_graph})
      string(REPLACE ":" ";" parts "${entry}")
      list(GET parts 0 name)
      if(name STREQUAL module)
        list(LENGTH parts count)
        set(allowed "")
        if(count GREATER 1)
          list(GET parts 1 allowed_text)
          string(REPLACE "," ";" allowed "${allowed_text}")
        endif()
      endif()
    endforeach()
    get_target_property(links ${target} LINK_LIBRARIES)
    if(NOT links)
      continue()
    endif()
    foreach(link ${links})
      if(NOT link MATCHES "^rlsf_" OR link STREQUAL "rlsf_warnings")
        continue()
      endif()
      rlsf_module_of(${link} linked)
      if(linked STREQUAL module)
        continue()  # a module's own libraries
      endif()
      if(NOT linked IN_LIST allowed)
        message(FATAL_ERROR "${target} (module ${module}) links ${link} (module ${linked}), "
                            "which the module graph of DESIGN.md does not allow "
                            "(cmake/RlsfTargets.cmake: ${module} may link ${allowed})")
      endif()
    endforeach()
  endforeach()
endfunction()
