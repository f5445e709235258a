# The calibration round trip (OpenCV detects and calibrates on our rendered targets) and the
# sensor model's statistics. OpenCV is the independent reference here: its detectors and
# calibration know nothing of Core.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d)

add_executable(dicraster-calibration-tests
  test_calibration_target.cpp
  test_opencv_calibration.cpp
  test_sensor_model.cpp
)
target_link_libraries(dicraster-calibration-tests PRIVATE DICRaster::Core GTest::gtest_main ${OpenCV_LIBS})
target_include_directories(dicraster-calibration-tests PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-calibration-tests PRIVATE -Wall -Wextra)
include(GoogleTest)
gtest_discover_tests(dicraster-calibration-tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
