# The Python module `hexshape` (pybind11 from Debian, for Debian's /usr/bin/python3): built into
# build/python/hexshape/ so that `PYTHONPATH=build/python /usr/bin/python3 -c 'import hexshape'`
# works. Skipped with a message when pybind11 or that Python's headers are missing.
set(HEXSHAPE_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
if(HEXSHAPE_FUZZ)
  # The fuzz build instruments every object for libFuzzer; an instrumented module cannot load.
  message(STATUS "hexshape Python module: skipped in the fuzz build")
  set(HEXSHAPE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
set(Python_EXECUTABLE ${HEXSHAPE_PYTHON})
find_package(Python 3 COMPONENTS Interpreter Development.Module NumPy)
if(Python_FOUND AND Python_NumPy_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT Python_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "hexshape Python module: skipped (needs pybind11-dev, python3-dev, python3-numpy for ${HEXSHAPE_PYTHON})")
  set(HEXSHAPE_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
set(HEXSHAPE_PYTHON_MODULE ON PARENT_SCOPE)

# The libraries go into a shared module: compile them position-independent.
set_target_properties(hexshape_mesh hexshape_boundary hexshape_metrics hexshape_optimizers hexshape_experiments PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)
pybind11_add_module(_hexshape module.cpp)
hexshape_needs_format_plugins(_hexshape)
target_link_libraries(_hexshape PRIVATE hexshape_experiments hexshape_optimizers hexshape_metrics hexshape_mesh)
set(package_dir ${CMAKE_BINARY_DIR}/python/hexshape)
set_target_properties(_hexshape PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
add_custom_command(TARGET _hexshape POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/hexshape/__init__.py ${package_dir}/__init__.py)
