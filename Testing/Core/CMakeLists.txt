add_executable(dicraster-core-tests
  test_elements.cpp
  test_camera.cpp
  test_camera_rig.cpp
  test_distortion_models.cpp
  test_texture.cpp
  test_render.cpp
  test_parallelogram.cpp
  test_tri3_coverage.cpp
  test_fill_rule.cpp
  test_scene_needs.cpp
  test_simd_shading.cpp
  test_validation.cpp
  test_memory_check.cpp
)
# Highway: the SIMD-width determinism test restricts the runtime dispatch (SetSupportedTargetsForTest).
find_package(hwy REQUIRED)
target_link_libraries(dicraster-core-tests PRIVATE DICRaster::Core GTest::gtest_main hwy::hwy ${OpenCV_LIBS})
target_include_directories(dicraster-core-tests PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-core-tests PRIVATE -Wall -Wextra)
include(GoogleTest)
gtest_discover_tests(dicraster-core-tests DISCOVERY_TIMEOUT 60)
