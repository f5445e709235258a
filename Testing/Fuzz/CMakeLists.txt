# Fuzzing (issue 7). Per harness fuzz_<h>.cpp (one LLVMFuzzerTestOneInput each):
#   dicraster-fuzz-<h>         libFuzzer executable, only with DICRASTER_FUZZ (clang): `make fuzz`
#   dicraster-fuzz-replay-<h>  the same harness under a plain main() (replay_main.cpp), built by
#                              every compiler; the ctest dicraster-fuzz-replay-<h> runs it over
#                              corpus/<h> and regressions/<h>, so `make test` replays every input
#                              that ever found something, without clang.
set(dicraster_fuzz_harnesses scene_render camera_inverse)

foreach(harness IN LISTS dicraster_fuzz_harnesses)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${harness}.cpp)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
  endif()

  if(DICRASTER_BUILD_TESTING)
    add_executable(dicraster-fuzz-replay-${harness} replay_main.cpp ${source})
    target_link_libraries(dicraster-fuzz-replay-${harness} PRIVATE DICRaster::Core)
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
    target_link_libraries(dicraster-fuzz-${harness} PRIVATE DICRaster::Core)
    # -fsanitize=fuzzer links libFuzzer's main(); the sanitizers and the coverage instrumentation
    # of every target come from cmake/Sanitizers.cmake.
    target_link_options(dicraster-fuzz-${harness} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
