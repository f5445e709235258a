# Fuzzing. Per harness fuzz_<h>.cpp (one LLVMFuzzerTestOneInput each):
#   dicraster-fuzz-<h>         libFuzzer executable, only with DICRASTER_FUZZ (clang): `make fuzz`
#   dicraster-fuzz-replay-<h>  the same harness under a plain main() (replay_main.cpp), built by
#                              every compiler; the ctest dicraster-fuzz-replay-<h> runs it over
#                              corpus/<h> and regressions/<h>, so `make test` replays every input
#                              that ever found something, without clang.
set(dicraster_fuzz_harnesses scene_render camera_inverse)
# The VTK side: vtkDICRasterFilter on datasets built from the bytes (filter_input), and
# the CLI's file readers on the bytes as a file (file_readers). With the VTK module only; `make
# fuzz` configures build-fuzz with it.
set(dicraster_fuzz_vtk_harnesses filter_input file_readers)
if(TARGET DICRaster::Filters)
  list(APPEND dicraster_fuzz_harnesses ${dicraster_fuzz_vtk_harnesses})
endif()

# What a VTK harness links besides Core: the module and the VTK modules it uses itself.
# VTK::IOExodus by its library file alone (Examples/CMakeLists.txt says why).
function(_dicraster_fuzz_link target harness)
  target_link_libraries(${target} PRIVATE DICRaster::Core)
  if(harness IN_LIST dicraster_fuzz_vtk_harnesses)
    target_link_libraries(${target} PRIVATE DICRaster::Filters VTK::CommonCore
      VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::IOLegacy)
    if(TARGET NetCDF::NetCDF AND TARGET hdf5::hdf5)
      target_link_libraries(${target} PRIVATE VTK::IOExodus)
    else()
      target_link_libraries(${target} PRIVATE $<TARGET_FILE:VTK::IOExodus>)
      target_include_directories(${target} PRIVATE
        $<TARGET_PROPERTY:VTK::IOExodus,INTERFACE_INCLUDE_DIRECTORIES>)
    endif()
  endif()
endfunction()

foreach(harness IN LISTS dicraster_fuzz_harnesses)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${harness}.cpp)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
  endif()

  if(DICRASTER_BUILD_TESTING)
    add_executable(dicraster-fuzz-replay-${harness} replay_main.cpp ${source})
    _dicraster_fuzz_link(dicraster-fuzz-replay-${harness} ${harness})
    target_compile_options(dicraster-fuzz-replay-${harness} PRIVATE -Wall -Wextra)
    add_test(NAME dicraster-fuzz-replay-${harness}
             COMMAND dicraster-fuzz-replay-${harness} ${inputs})
    # The corpus was grown with the open findings' filters on (as `make fuzz` runs); without them
    # its inputs near an open finding would fail the test until Core is fixed.
    set_tests_properties(dicraster-fuzz-replay-${harness} PROPERTIES LABELS fuzz-replay
                         ENVIRONMENT DICRASTER_FUZZ_SKIP_OPEN=1)
  endif()

  if(DICRASTER_FUZZ)
    add_executable(dicraster-fuzz-${harness} ${source})
    _dicraster_fuzz_link(dicraster-fuzz-${harness} ${harness})
    # -fsanitize=fuzzer links libFuzzer's main(); the sanitizers and the coverage instrumentation
    # of every target come from cmake/Sanitizers.cmake.
    target_link_options(dicraster-fuzz-${harness} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
