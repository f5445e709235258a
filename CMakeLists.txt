cmake_minimum_required(VERSION 3.25)
# C is enabled because ParaView's package configuration runs C try-compiles.
project(DICRaster VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Release with debug info: optimised like Release, still debuggable and profilable.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG" CACHE STRING "" FORCE)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(DICRASTER_WITH_VTK "Build the VTK module, ParaView plugin and Python package" ON)
option(DICRASTER_BUILD_TESTING "Build the tests and dicraster-verify" ON)

include(GNUInstallDirs)
enable_testing()

add_subdirectory(Core)
if(DICRASTER_BUILD_TESTING)
  add_subdirectory(Testing)
endif()
if(DICRASTER_WITH_VTK)
  add_subdirectory(Filters)
  add_subdirectory(Plugin)
  add_subdirectory(Python)
  add_subdirectory(Examples)
endif()

# build/env.sh: use the build tree from /usr/bin/python3, pvpython, pvbatch and paraview.
include(cmake/DICRasterEnv.cmake)
include(cmake/Sanitizers.cmake)  # DICRASTER_SANITIZE, DICRASTER_FUZZ, Testing/Fuzz
