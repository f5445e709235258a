# Core: the rasteriser with no VTK dependency.
#   Eigen   small fixed-size linear algebra (header-only, the field's standard)
#   oneTBB  work-stealing task parallelism over tiles and frame-camera jobs
#   Highway portable explicit SIMD with runtime dispatch (one binary: AVX2 and AVX-512 paths)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(hwy REQUIRED)

add_library(DICRasterCore
  src/element.cpp
  src/distortion.cpp
  src/camera.cpp
  src/camera_rig.cpp
  src/texture.cpp
  src/shader.cpp
  src/mesh.cpp
  src/sensor.cpp
  src/geometry.cpp
  src/element_inverse.cpp
  src/binning.cpp
  src/raster.cpp
  src/render.cpp
  src/memory.cpp
  src/geometry_cache.cpp
  src/calibration_target.cpp
  src/sensor_model.cpp
  src/simd/hull_compact.cpp
  src/simd/newton_batch.cpp
  src/simd/nodal_shade.cpp
  src/simd/texture_cubic_batch.cpp
  src/simd/tri3_cover.cpp
  src/simd/parallelogram_cover.cpp
  src/simd/resolve_single.cpp
)
add_library(DICRaster::Core ALIAS DICRasterCore)
target_include_directories(DICRasterCore PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(DICRasterCore PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(DICRasterCore PUBLIC Eigen3::Eigen PRIVATE TBB::tbb hwy::hwy)
# -ffp-contract=off: a * b + c is two roundings in every kernel unless it says MulAdd. GCC would
# otherwise fuse them where the target has FMA (AVX2, AVX-512) and not where it has none (SSE4,
# the scalar reference), so the same kernel would give other bits on an SSE4 machine.
target_compile_options(DICRasterCore PRIVATE -Wall -Wextra -ffp-contract=off)
set_target_properties(DICRasterCore PROPERTIES OUTPUT_NAME dicraster_core)

install(TARGETS DICRasterCore LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/dicraster DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
