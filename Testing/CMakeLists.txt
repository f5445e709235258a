find_package(GTest REQUIRED)
# OpenCV is the independent reference for the camera model, used only in tests.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)

add_subdirectory(Core)
add_subdirectory(Verify)
add_subdirectory(Calibration)
add_subdirectory(Bench)
