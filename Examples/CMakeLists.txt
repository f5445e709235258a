# Examples: dicraster-demo uses the Core API only (no VTK); dicraster-pipeline is a VTK pipeline.
#   dicraster-demo  stereo pair of a quad8 plate under uniform stretch -> <dir>/*.png (a Core API
#                   example; `make demo` runs PlateWithHole/demo.py, a Python script needing no
#                   build step of its own, through the package and the filter)
# OpenCV is used here only to write the images (imgcodecs).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

add_executable(dicraster-demo Cxx/stereo_demo.cpp)
target_link_libraries(dicraster-demo PRIVATE DICRaster::Core opencv_core opencv_imgcodecs)
target_include_directories(dicraster-demo PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-demo PRIVATE -Wall -Wextra)
install(TARGETS dicraster-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# dicraster-pipeline  C++ VTK pipeline: VTU or Exodus reader -> vtkDICRasterFilter -> PNG/TIFF
# (against ParaView's VTK; the VTK targets are imported globally by cmake/DICRasterParaView.cmake).
add_executable(dicraster-pipeline Cxx/pipeline.cxx)
target_link_libraries(dicraster-pipeline PRIVATE DICRaster::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::ImagingCore
  VTK::IOImage VTK::IOXML)
# VTK::IOExodus's link interface names the NetCDF::NetCDF and hdf5::hdf5 targets, whose CMake
# packages only come with -dev packages nothing else here needs; linking its library file alone is
# enough, the dynamic loader finds its own dependencies.
if (TARGET NetCDF::NetCDF AND TARGET hdf5::hdf5)
  target_link_libraries(dicraster-pipeline PRIVATE VTK::IOExodus)
else ()
  target_link_libraries(dicraster-pipeline PRIVATE $<TARGET_FILE:VTK::IOExodus>)
endif ()
target_compile_options(dicraster-pipeline PRIVATE -Wall -Wextra)
install(TARGETS dicraster-pipeline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if (DICRASTER_BUILD_TESTING)
  # A generated hex20 plate with a displacement array, rendered by two cameras.
  set(pipeline_dir ${CMAKE_CURRENT_BINARY_DIR}/pipeline)
  add_test(NAME dicraster-example-pipeline-input
    COMMAND dicraster-pipeline --make-example ${pipeline_dir}/plate.vtu)
  add_test(NAME dicraster-example-pipeline
    COMMAND dicraster-pipeline --displacement disp ${pipeline_dir}/plate.vtu ${pipeline_dir}/out)
  # Examples/MPI/sweep.py on 2 ranks through pvbatch, small; skipped without mpirun.
  find_program(DICRASTER_MPIRUN mpirun)
  if (DICRASTER_MPIRUN AND DICRASTER_PVBATCH)
    add_test(NAME dicraster-example-mpi-sweep
      COMMAND ${PROJECT_SOURCE_DIR}/cmake/with-env.sh ${PROJECT_BINARY_DIR}/env.sh
              ${DICRASTER_PYTHON} -m dicraster.distribute 2 ${DICRASTER_PVBATCH} --symmetric
              ${CMAKE_CURRENT_SOURCE_DIR}/MPI/sweep.py --out ${CMAKE_CURRENT_BINARY_DIR}/mpi-sweep
              --frames 2 --size 160x120)
    set_tests_properties(dicraster-example-mpi-sweep PROPERTIES
      LABELS "vtk;example;mpi" TIMEOUT 180 PASS_REGULAR_EXPRESSION "files of 8 variants on 2 rank")
  endif ()
  set_tests_properties(dicraster-example-pipeline-input PROPERTIES
    FIXTURES_SETUP dicraster_pipeline_input LABELS "vtk;example" TIMEOUT 60)
  set_tests_properties(dicraster-example-pipeline PROPERTIES
    FIXTURES_REQUIRED dicraster_pipeline_input LABELS "vtk;example" TIMEOUT 120)
endif ()
