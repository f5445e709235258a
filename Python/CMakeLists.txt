# The `dicraster` Python package: Python/dicraster/*.py plus the wrapped DICRaster::Filters
# extension (built in Filters/), side by side in <build>/${DICRASTER_PYTHON_DESTINATION}/dicraster
# and <prefix>/${DICRASTER_PYTHON_DESTINATION}/dicraster.
include(${PROJECT_SOURCE_DIR}/cmake/DICRasterParaView.cmake)

set(dicraster_python_files
  dicraster/__init__.py)

set(dicraster_python_outputs)
foreach (file IN LISTS dicraster_python_files)
  set(output "${PROJECT_BINARY_DIR}/${DICRASTER_PYTHON_DESTINATION}/${file}")
  add_custom_command(
    OUTPUT  "${output}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${file}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different
            "${CMAKE_CURRENT_SOURCE_DIR}/${file}" "${output}"
    COMMENT "Copying ${file} into the build tree")
  list(APPEND dicraster_python_outputs "${output}")
  get_filename_component(subdir "${file}" DIRECTORY)
  install(FILES "${file}" DESTINATION "${DICRASTER_PYTHON_DESTINATION}/${subdir}")
endforeach ()
add_custom_target(dicraster-python ALL DEPENDS ${dicraster_python_outputs})

if (DICRASTER_BUILD_TESTING)
  set(with_env ${PROJECT_SOURCE_DIR}/cmake/with-env.sh ${PROJECT_BINARY_DIR}/env.sh)
  # (a) Debian's /usr/bin/python3 imports the package and projects a point with a known camera.
  add_test(NAME dicraster-python-camera
    COMMAND ${with_env} ${DICRASTER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/Testing/test_camera.py)
  # The same package from ParaView's interpreters.
  add_test(NAME dicraster-pvpython-import
    COMMAND ${with_env} ${DICRASTER_PVPYTHON} --force-offscreen-rendering
            ${CMAKE_CURRENT_SOURCE_DIR}/Testing/test_camera.py)
  add_test(NAME dicraster-pvbatch-import
    COMMAND ${with_env} ${DICRASTER_PVBATCH} --force-offscreen-rendering
            ${CMAKE_CURRENT_SOURCE_DIR}/Testing/test_camera.py)
  set_tests_properties(dicraster-python-camera dicraster-pvpython-import dicraster-pvbatch-import
    PROPERTIES TIMEOUT 120 LABELS "vtk;python"
               # pvbatch initialises MPI; OpenMPI refuses to run as root without these.
               ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif ()
