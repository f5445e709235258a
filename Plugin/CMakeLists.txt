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
  set(with_env ${PROJECT_SOURCE_DIR}/cmake/with-env.sh ${PROJECT_BINARY_DIR}/env.sh)
  set(testing_dir ${CMAKE_CURRENT_SOURCE_DIR}/Testing)
  set(examples_dir ${PROJECT_SOURCE_DIR}/Examples/ParaView)
  set(plugin_so "${DICRASTER_PLUGIN_DIR}/DICRaster.so")
  find_program(DICRASTER_PARAVIEW NAMES paraview HINTS "${ParaView_PREFIX_PATH}/bin" /usr/bin
    DOC "ParaView's GUI client (GUI test)")
  # ParaView's render windows are X windows, also offscreen: tests that render run under Xvfb,
  # each on a server of its own that picks its display itself and does not reset between clients
  # (cmake/with-xvfb.sh: Xvfb -displayfd -noreset).
  find_program(DICRASTER_XVFB NAMES Xvfb DOC "Xvfb (tests that render)")
  if (DICRASTER_XVFB)
    set(xvfb ${PROJECT_SOURCE_DIR}/cmake/with-xvfb.sh)
  else ()
    message(WARNING "Xvfb not found: the ParaView state and GUI tests are not added and the "
                    "plugin test skips its render-view check")
    set(xvfb)
  endif ()

  # 1. pvpython: proxies, defaults, groups, enumerations, array lists, rigs and images.
  add_test(NAME dicraster-plugin-pvpython
    COMMAND ${with_env} ${xvfb} ${DICRASTER_PVPYTHON} --force-offscreen-rendering
            ${testing_dir}/test_plugin.py "${plugin_so}")
  # 2. pvbatch runs the example script; its PNG and YAML files are checked from /usr/bin/python3.
  add_test(NAME dicraster-pvbatch-render-stereo
    COMMAND ${with_env} ${DICRASTER_PYTHON} ${testing_dir}/test_render_stereo.py
            ${DICRASTER_PVBATCH} ${examples_dir}/render_stereo.py)
  set_tests_properties(dicraster-plugin-pvpython dicraster-pvbatch-render-stereo PROPERTIES
    TIMEOUT 300 LABELS "vtk;plugin"
    # pvbatch initialises MPI; OpenMPI refuses to run as root without these.
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  # 1b. pvpython: the "Camera Rig" output port: its name and view hint, shown on Apply,
  #     the geometry of a distorted stereo rig against an independent back-projection.
  add_test(NAME dicraster-plugin-rig
    COMMAND ${with_env} ${xvfb} ${DICRASTER_PVPYTHON} --force-offscreen-rendering
            ${testing_dir}/test_rig_plugin.py "${plugin_so}")
  set_tests_properties(dicraster-plugin-rig PROPERTIES
    TIMEOUT 300 LABELS "vtk;plugin"
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  if (DICRASTER_XVFB)
    set_tests_properties(dicraster-plugin-pvpython dicraster-plugin-rig PROPERTIES
      RESOURCE_LOCK xvfb)
    # 3. The example state file loads on the bundled data and shows both cameras' images.
    add_test(NAME dicraster-paraview-state
      COMMAND ${with_env} ${xvfb} ${DICRASTER_PVPYTHON} ${testing_dir}/test_state.py
              "${plugin_so}" ${examples_dir}/dic_stereo.pvsm ${examples_dir}/data
              ${CMAKE_CURRENT_BINARY_DIR}/state-test)
    set_tests_properties(dicraster-paraview-state PROPERTIES
      TIMEOUT 300 LABELS "vtk;plugin" RESOURCE_LOCK xvfb)
    # 4. The GUI client: the script applies the filter, saves a screenshot and checks its pixels;
    #    SystemExit from the script ends the client with the script's status. TIMEOUT in case a
    #    dialog ever blocks the client.
    if (DICRASTER_PARAVIEW)
      add_test(NAME dicraster-paraview-gui
        COMMAND ${with_env} ${xvfb} ${DICRASTER_PARAVIEW} --dr
                --script=${testing_dir}/gui_screenshot.py)
      set_tests_properties(dicraster-paraview-gui PROPERTIES
        TIMEOUT 180 LABELS "vtk;plugin;gui" RESOURCE_LOCK xvfb
        ENVIRONMENT "DICRASTER_GUI_PLUGIN=${plugin_so};DICRASTER_GUI_DATA=${examples_dir}/data;DICRASTER_GUI_OUT=${CMAKE_CURRENT_BINARY_DIR};DICRASTER_GUI_COPY=${PROJECT_BINARY_DIR}/gui_screenshot.png")
    endif ()
  endif ()
endif ()
