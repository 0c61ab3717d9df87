# MuJoCo 2.2.2's own CMake config needs OpenGL and qhull headers to generate; simulation needs
# neither, so make an imported target from the header and the shared library.
find_path(MUJOCO_INCLUDE_DIR NAMES mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY NAMES mujoco)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(MuJoCo REQUIRED_VARS MUJOCO_LIBRARY MUJOCO_INCLUDE_DIR)
if(MuJoCo_FOUND AND NOT TARGET MuJoCo::mujoco)
  add_library(MuJoCo::mujoco UNKNOWN IMPORTED)
  set_target_properties(MuJoCo::mujoco PROPERTIES
    IMPORTED_LOCATION "${MUJOCO_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${MUJOCO_INCLUDE_DIR}")
endif()
