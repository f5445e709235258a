# The ParaView plugin DICRaster (Plugin/DICRaster/paraview.plugin): the DICRaster::Filters module
# plus its server-manager XML. Built per ParaView 5.11's plugin convention
# (paraview_plugin_scan/paraview_plugin_build; the plugin's own CMakeLists.txt calls
# paraview_add_plugin). It lives in a subdirectory because paraview_plugin_build()
# add_subdirectory()s the directory holding paraview.plugin, and the top level adds this one.
include(${PROJECT_SOURCE_DIR}/cmake/DICRasterParaView.cmake)

set(BUILD_SHARED_LIBS ON)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

paraview_plugin_scan(
  PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/DICRaster/paraview.plugin"
  PROVIDES_PLUGINS  dicraster_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)

paraview_plugin_build(
  PLUGINS              ${dicraster_plugins}
  RUNTIME_DESTINATION  "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION  "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "${DICRASTER_PLUGIN_SUBDIRECTORY}"
  PLUGINS_FILE_NAME    "dicraster.plugins.xml"
  INSTALL_HEADERS      OFF)

set(DICRASTER_PLUGIN_DIR
  "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/${DICRASTER_PLUGIN_SUBDIRECTORY}/DICRaster")
set_property(GLOBAL PROPERTY DICRASTER_PLUGIN_DIR "${DICRASTER_PLUGIN_DIR}")

if (DICRASTER_BUILD_TESTING)
  # pvpython loads the plugin from the build tree and creates the "DIC Camera Images" proxy.
  add_test(NAME dicraster-plugin-pvpython
    COMMAND ${PROJECT_SOURCE_DIR}/cmake/with-env.sh ${PROJECT_BINARY_DIR}/env.sh
            ${DICRASTER_PVPYTHON} --force-offscreen-rendering
            ${CMAKE_CURRENT_SOURCE_DIR}/Testing/test_plugin.py
            "${DICRASTER_PLUGIN_DIR}/DICRaster.so")
  set_tests_properties(dicraster-plugin-pvpython PROPERTIES TIMEOUT 120 LABELS "vtk;plugin")
endif ()
