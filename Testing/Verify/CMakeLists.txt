# dicraster-verify: the paper's verification cases (sec. 4) against independent references.
add_executable(dicraster-verify
  dicraster_verify.cpp
  references.cpp
  hard_cases.cpp
  hard_reference.cpp
  hard_views.cpp
  hard_scale.cpp
  hard_tolerance.cpp
)
target_link_libraries(dicraster-verify PRIVATE DICRaster::Core ${OpenCV_LIBS})
target_include_directories(dicraster-verify PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-verify PRIVATE -Wall -Wextra)
add_test(NAME dicraster-verify COMMAND dicraster-verify)
# The hard-case suite: the quick subset is a cheap selection of every family (about 20-30 s
# on 2 cores); the full suite: dicraster-verify --hard.
add_test(NAME dicraster-verify-hard-quick COMMAND dicraster-verify --hard --quick)
install(TARGETS dicraster-verify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
