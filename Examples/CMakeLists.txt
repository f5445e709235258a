# Examples: programs written against the Core API only (no VTK).
#   dicraster-demo  stereo pair of a quad8 plate under uniform stretch -> build/demo/*.png
# OpenCV is used here only to write the images (imgcodecs).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

add_executable(dicraster-demo Cxx/stereo_demo.cpp)
target_link_libraries(dicraster-demo PRIVATE DICRaster::Core opencv_core opencv_imgcodecs)
target_include_directories(dicraster-demo PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-demo PRIVATE -Wall -Wextra)
install(TARGETS dicraster-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
