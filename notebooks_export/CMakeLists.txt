# rlsf_notebooks_export: run and sweep folders -> Jupyter notebooks (nlohmann-json) and PNG plots
# (cairo, Debian's libcairo2-dev through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
rlsf_add_library(rlsf_notebooks_export
  SOURCES run_data.cpp plan.cpp plot.cpp notebook.cpp export.cpp
  DEPS rlsf_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt PkgConfig::CAIRO)
