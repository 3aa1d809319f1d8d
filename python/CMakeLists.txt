# The Python module `dembond` (docs/python.md): the package folder python/dembond/ in the
# build tree, holding __init__.py and the compiled _dembond extension, so that
# PYTHONPATH=build/release/python python3 -c "import dembond" works.
pybind11_add_module(_dembond NO_EXTRAS module.cpp)  # NO_EXTRAS: no link-time optimisation (its serial-LTRANS warning)
target_link_libraries(_dembond PRIVATE dembond_lib)
target_include_directories(_dembond PRIVATE ${CMAKE_SOURCE_DIR}/src)
set(DEMBOND_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/dembond)
set_target_properties(_dembond PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${DEMBOND_PYTHON_PACKAGE})
add_custom_command(OUTPUT ${DEMBOND_PYTHON_PACKAGE}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/dembond/__init__.py
                           ${DEMBOND_PYTHON_PACKAGE}/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dembond/__init__.py)
add_custom_target(dembond_python_package ALL DEPENDS ${DEMBOND_PYTHON_PACKAGE}/__init__.py)
add_dependencies(_dembond dembond_python_package)
