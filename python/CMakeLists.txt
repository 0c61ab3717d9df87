# The `rlsf` Python module: the package python/rlsf (pure Python) and its C++ half rlsf._rlsf
# (pybind11), laid out in build/python/rlsf so that PYTHONPATH=build/python imports it.
pybind11_add_module(_rlsf MODULE module.cpp envs_binding.cpp cost_binding.cpp train_binding.cpp)
target_link_libraries(_rlsf PRIVATE rlsf_envs rlsf_cost_learning rlsf_algorithms rlsf_solvers rlsf_core
                                    rlsf_warnings)
target_compile_definitions(_rlsf PRIVATE RLSF_VERSION="${PROJECT_VERSION}")
set(rlsf_python_dir ${PROJECT_BINARY_DIR}/python/rlsf)
set_target_properties(_rlsf PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${rlsf_python_dir})
configure_file(rlsf/__init__.py ${rlsf_python_dir}/__init__.py COPYONLY)
set(RLSF_PYTHON_PATH ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the built module")
