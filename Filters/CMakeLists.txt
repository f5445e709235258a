# VTK layer: the DICRaster::Filters module (Filters/DICRasterFilters/vtk.module) and its Python
# wrapping, built against ParaView 5.11's VTK 9.2 (the only VTK this project uses).
#
# The module lives in a subdirectory because vtk_module_build() add_subdirectory()s the directory
# holding vtk.module, and the top-level CMakeLists.txt already adds this one.
include(${PROJECT_SOURCE_DIR}/cmake/DICRasterParaView.cmake)

set(BUILD_SHARED_LIBS ON)
# Installed libraries find ParaView's (outside the default linker path) through their RUNPATH.
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

vtk_module_scan(
  MODULE_FILES     "${CMAKE_CURRENT_SOURCE_DIR}/DICRasterFilters/vtk.module"
  REQUEST_MODULES  DICRaster::Filters
  PROVIDES_MODULES dicraster_modules
  HIDE_MODULES_FROM_CACHE ON)

vtk_module_build(
  MODULES             ${dicraster_modules}
  PACKAGE             DICRaster
  INSTALL_HEADERS     ON
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/dicraster/vtk"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  ARCHIVE_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/dicraster"
  ENABLE_WRAPPING     ON)

# Python: the extension module lands in <pkg dir>/dicraster/ beside the package's pure-Python
# files (Python/), so `from dicraster import vtkDICCamera` works from the build and install trees.
vtk_module_wrap_python(
  MODULES            ${dicraster_modules}
  TARGET             DICRaster::FiltersPython
  PYTHON_PACKAGE     dicraster
  MODULE_DESTINATION "${DICRASTER_PYTHON_DESTINATION}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  CMAKE_DESTINATION  "${CMAKE_INSTALL_LIBDIR}/cmake/dicraster"
  INSTALL_HEADERS    OFF
  BUILD_STATIC       OFF)

# A C++ test of the module: vtkDICRasterFilter's "Camera Rig" output port.
if (DICRASTER_BUILD_TESTING)
  add_executable(dicraster-camera-rig-test Testing/TestDICCameraRig.cxx)
  target_link_libraries(dicraster-camera-rig-test PRIVATE DICRaster::Filters
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::FiltersSources)
  target_compile_options(dicraster-camera-rig-test PRIVATE -Wall -Wextra)
  add_test(NAME dicraster-camera-rig-cxx COMMAND dicraster-camera-rig-test)
  set_tests_properties(dicraster-camera-rig-cxx PROPERTIES TIMEOUT 120 LABELS "vtk")
endif ()
