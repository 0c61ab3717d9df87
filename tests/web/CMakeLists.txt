# The labelling queue (always built) and, with cpp-httplib (RLSF_WITH_WEB), the page's HTTP API
# through httplib's client on a free port.
rlsf_add_test(web_label_queue_test SOURCES label_queue_test.cpp DEPS rlsf_web rlsf_cost_learning)
if(RLSF_WITH_WEB)
  rlsf_add_test(web_label_server_test SOURCES label_server_test.cpp
                DEPS rlsf_web_server rlsf_cost_learning PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                     Threads::Threads)
  rlsf_add_test(web_segment_frames_test SOURCES segment_frames_test.cpp
                DEPS rlsf_web_server rlsf_cost_learning rlsf_envs PkgConfig::HTTPLIB
                     nlohmann_json::nlohmann_json Threads::Threads)
  rlsf_add_test(web_feedback_wait_test SOURCES web_feedback_wait_test.cpp
                DEPS rlsf_web_server rlsf_cost_learning PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                     Threads::Threads)
endif()

# rlsf label end to end (needs python3 for the HTTP requests and JSON checks).
if(TARGET rlsf AND RLSF_WITH_WEB)
  add_test(NAME web_label_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/label_cli_test.sh
                                      $<TARGET_FILE:rlsf>)
  set_tests_properties(web_label_cli PROPERTIES TIMEOUT 300)
endif()

# feedback.evaluator web: a training that waits for labels on the page at each query round, a stop
# while waiting and a resume at the same round (python3 is the person, over the HTTP API).
if(TARGET rlsf AND RLSF_WITH_WEB)
  add_test(NAME web_feedback_training
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web_feedback_test.py
                   $<TARGET_FILE:rlsf> ${PROJECT_SOURCE_DIR}/configs)
  set_tests_properties(web_feedback_training PROPERTIES TIMEOUT 300)
endif()

# The page's own script under node, against the real server (no browser: a stand-in DOM and
# canvas; see page_test.js). Node comes with scripts/install-deps.sh (Debian nodejs).
find_program(RLSF_NODE_EXECUTABLE NAMES node nodejs)
if(TARGET rlsf AND RLSF_WITH_WEB AND RLSF_NODE_EXECUTABLE)
  add_test(NAME web_page_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/page_test.sh
                                        $<TARGET_FILE:rlsf> ${RLSF_NODE_EXECUTABLE})
  set_tests_properties(web_page_script PROPERTIES TIMEOUT 120)
endif()

# The page in a real browser: headless chromium through chromedriver and selenium (installed by
# `scripts/install-deps.sh --test`, which `make test` runs), clicking and typing labels.
find_program(RLSF_CHROMIUM NAMES chromium)
find_program(RLSF_CHROMEDRIVER NAMES chromedriver)
if(TARGET rlsf AND RLSF_WITH_WEB AND RLSF_CHROMIUM AND RLSF_CHROMEDRIVER)
  add_test(NAME web_page_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py $<TARGET_FILE:rlsf>)
  set_tests_properties(web_page_browser PROPERTIES TIMEOUT 300)
endif()
