# Generates ${PROJECT_BINARY_DIR}/env.sh (from cmake/env.sh.in) at configure time: source it to use
# the build tree from /usr/bin/python3, pvpython, pvbatch and paraview without installing.
# Included at the end of the top-level CMakeLists.txt, after every directory has registered its
# output locations as global properties.
get_property(_dicraster_python_destination GLOBAL PROPERTY DICRASTER_PYTHON_DESTINATION)
get_property(_dicraster_plugin_dir GLOBAL PROPERTY DICRASTER_PLUGIN_DIR)

set(DICRASTER_ENV_LIBRARY_DIR "${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
set(DICRASTER_ENV_BIN_DIR "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
set(DICRASTER_ENV_PYTHON_DIR "")
set(DICRASTER_ENV_WRAPPED_DIR "")
if (_dicraster_python_destination)
  # The package (dicraster/__init__.py) and the wrapped module (dicraster/DICRasterFilters*.so)
  # share this directory: vtk_module_wrap_python(PYTHON_PACKAGE dicraster) puts the extension
  # into the package.
  set(DICRASTER_ENV_PYTHON_DIR "${PROJECT_BINARY_DIR}/${_dicraster_python_destination}")
  set(DICRASTER_ENV_WRAPPED_DIR "${PROJECT_BINARY_DIR}/${_dicraster_python_destination}")
endif ()
set(DICRASTER_ENV_PLUGIN_DIR "${_dicraster_plugin_dir}")
if (NOT DEFINED DICRASTER_PYTHON)
  set(DICRASTER_PYTHON "/usr/bin/python3")
endif ()

configure_file("${CMAKE_CURRENT_LIST_DIR}/env.sh.in" "${PROJECT_BINARY_DIR}/env.sh" @ONLY)
