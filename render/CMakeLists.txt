# rlsf_render: pictures (cairo, found through pkg-config: Debian's libcairo2-dev): PNG canvases,
# the top-down scenes and episodes of the tasks in a plane, cost maps.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
rlsf_add_library(rlsf_render
  SOURCES canvas.cpp top_down.cpp cost_map.cpp
  DEPS rlsf_envs rlsf_core PkgConfig::CAIRO
  PRIVATE_DEPS fmt::fmt)
