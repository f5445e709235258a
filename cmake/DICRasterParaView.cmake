# Finds ParaView 5.11 (and with it its VTK 9.2, the only VTK this project uses) for the VTK layer.
# Included by every directory that uses ParaView's or VTK's CMake API (Filters/, Plugin/, Python/):
# imported targets are made global the first time, the variables are set in each including scope.

# Debian's /usr/bin/python3 is the interpreter ParaView's Python modules are built for; another
# `python3` earlier on PATH (pyenv, conda, a venv) cannot import them.
set(DICRASTER_PYTHON "/usr/bin/python3" CACHE FILEPATH
  "Python interpreter that can import ParaView's vtkmodules (tests, env.sh)")
if (NOT DEFINED Python3_EXECUTABLE AND EXISTS "${DICRASTER_PYTHON}")
  set(Python3_EXECUTABLE "${DICRASTER_PYTHON}" CACHE FILEPATH "Python 3 interpreter")
endif ()

if (NOT DEFINED ParaView_DIR AND EXISTS "/usr/lib/x86_64-linux-gnu/cmake/paraview-5.11")
  set(ParaView_DIR "/usr/lib/x86_64-linux-gnu/cmake/paraview-5.11" CACHE PATH "ParaView package")
endif ()

# Only the components used: a bare find_package(ParaView) looks for every third-party package any
# VTK module could need (HDF5, NetCDF, ...), most of whose -dev packages are not installed.
set(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL ON)
find_package(ParaView 5.11 REQUIRED COMPONENTS RemotingCore RemotingServerManager)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel WrappingPythonCore Python)
unset(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL)

if (NOT PARAVIEW_USE_PYTHON)
  message(FATAL_ERROR "DICRaster needs a ParaView built with Python (python3-paraview).")
endif ()
if (NOT DEFINED Python3_VERSION_MAJOR)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
endif ()

# Where the `dicraster` Python package goes, relative to the build tree and the install prefix.
# lib/python3.X/dist-packages under /usr/local is on Debian's sys.path.
set(DICRASTER_PYTHON_DESTINATION
  "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
# ParaView plugins: <libdir>/paraview-5.11/plugins/DICRaster/DICRaster.so
set(DICRASTER_PLUGIN_SUBDIRECTORY "paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins")

set_property(GLOBAL PROPERTY DICRASTER_PYTHON_DESTINATION "${DICRASTER_PYTHON_DESTINATION}")
set_property(GLOBAL PROPERTY DICRASTER_PLUGIN_SUBDIRECTORY "${DICRASTER_PLUGIN_SUBDIRECTORY}")

find_program(DICRASTER_PVPYTHON NAMES pvpython HINTS "${ParaView_PREFIX_PATH}/bin" /usr/bin
  DOC "ParaView's pvpython (tests)")
find_program(DICRASTER_PVBATCH NAMES pvbatch HINTS "${ParaView_PREFIX_PATH}/bin" /usr/bin
  DOC "ParaView's pvbatch (tests)")
