# dicraster-bench: the paper's performance benchmarks (sec. 5). Not a test: it times.
# OpenCV imgcodecs writes Benchmark 4's 8-bit images (cv::imwrite) and reads them back.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
add_executable(dicraster-bench dicraster_bench.cpp bench_raster.cpp bench_geometry.cpp bench_ablation.cpp
               bench_dic.cpp bench_roofline.cpp bench_riley.cpp bench_report.cpp
               bench_accuracy.cpp bench_static.cpp)
target_link_libraries(dicraster-bench PRIVATE DICRaster::Core opencv_core opencv_imgcodecs)
target_include_directories(dicraster-bench PRIVATE ${OpenCV_INCLUDE_DIRS})
# Rows are built with designated initializers that leave the rest defaulted on purpose.
target_compile_options(dicraster-bench PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
# --compare-riley runs this script unless --riley-script names another.
target_compile_definitions(dicraster-bench PRIVATE
  DICRASTER_BENCH_RILEY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/riley/riley_bench.py")
install(TARGETS dicraster-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
