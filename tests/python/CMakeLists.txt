# The pytest suite of the Python module, one ctest entry a file (they run in parallel), with
# Debian's interpreter (the one the module is built for), PYTHONPATH at the built module.
if(RLSF_WITH_PYTHON)
  foreach(part envs cost train example)
    add_test(NAME python_${part}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/test_${part}.py
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${part} PROPERTIES
      TIMEOUT 600 LABELS python
      ENVIRONMENT "PYTHONPATH=${RLSF_PYTHON_PATH};RLSF_BINARY=$<TARGET_FILE:rlsf>;RLSF_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
