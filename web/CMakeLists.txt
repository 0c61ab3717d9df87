# rlsf_web: the labelling queue (query files in; a durable label log, labels.csv and feedback.csv
# out), which needs no web library; rlsf_web_server: the page and its JSON API over the queue
# (cpp-httplib, RLSF_WITH_WEB), with the segments' frames replayed in the tasks, what `rlsf label`
# serves.
rlsf_add_library(rlsf_web
  SOURCES label_queue.cpp
  DEPS rlsf_core
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
if(RLSF_WITH_WEB)
  rlsf_add_library(rlsf_web_server
    SOURCES label_server.cpp label_page.cpp web_feedback.cpp segment_frames.cpp
    DEPS rlsf_web rlsf_cost_learning rlsf_envs rlsf_render
    PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads fmt::fmt nlohmann_json::nlohmann_json)
endif()
