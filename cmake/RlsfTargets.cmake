# Helpers shared by every folder's CMakeLists.txt.

# Warnings as errors for our own code only (never for third-party headers, which come in as SYSTEM).
# -Wno-maybe-uninitialized -Wno-array-bounds: GCC 12 reports false positives inside its own
# avx512fintrin.h (masked loads of small fixed-size vectors) when
# Eigen's AVX-512 kernels are inlined into our code (-march=native on AVX-512 machines).
# -Wno-restrict: GCC 12's false positive on std::string concatenation (GCC bug 105651).
add_library(rlsf_warnings INTERFACE)
target_compile_options(rlsf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                               -Wno-psabi -Wno-maybe-uninitialized -Wno-array-bounds -Wno-restrict
                                               $<$<BOOL:${RLSF_WERROR}>:-Werror>)

# rlsf_add_library(NAME SOURCES ... DEPS ...): one library target per module.
function(rlsf_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE rlsf_warnings ${ARG_PRIVATE_DEPS})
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
