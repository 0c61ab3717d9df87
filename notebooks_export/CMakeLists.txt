# rlsf_notebooks_export: run and sweep folders -> Jupyter notebooks (nlohmann-json) and PNG plots
# (drawn on render/'s cairo canvas).
rlsf_add_library(rlsf_notebooks_export
  SOURCES run_data.cpp plan.cpp plot.cpp notebook.cpp export.cpp
  DEPS rlsf_render rlsf_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)
