# dicraster-bench: the paper's performance benchmarks (sec. 5). Not a test: it times.
add_executable(dicraster-bench dicraster_bench.cpp bench_raster.cpp bench_geometry.cpp bench_ablation.cpp)
target_link_libraries(dicraster-bench PRIVATE DICRaster::Core)
target_compile_options(dicraster-bench PRIVATE -Wall -Wextra)
install(TARGETS dicraster-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
