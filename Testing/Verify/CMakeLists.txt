# dicraster-verify: the paper's verification cases (sec. 4) against independent references.
add_executable(dicraster-verify
  dicraster_verify.cpp
  references.cpp
)
target_link_libraries(dicraster-verify PRIVATE DICRaster::Core ${OpenCV_LIBS})
target_include_directories(dicraster-verify PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-verify PRIVATE -Wall -Wextra)
add_test(NAME dicraster-verify COMMAND dicraster-verify)
install(TARGETS dicraster-verify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
