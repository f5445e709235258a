# dicraster-verify: the paper's verification cases (sec. 4) against independent references.
add_executable(dicraster-verify
  dicraster_verify.cpp
  references.cpp
  hard_cases.cpp
  hard_reference.cpp
  hard_views.cpp
  hard_scale.cpp
)
target_link_libraries(dicraster-verify PRIVATE DICRaster::Core ${OpenCV_LIBS})
target_include_directories(dicraster-verify PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(dicraster-verify PRIVATE -Wall -Wextra)
add_test(NAME dicraster-verify COMMAND dicraster-verify)
# Issue 5's hard-case suite: the quick subset holds only rows that pass with today's engine (about
# 20 s); the full suite, with the failing rows that are findings for the engine: dicraster-verify --hard.
add_test(NAME dicraster-verify-hard-quick COMMAND dicraster-verify --hard --quick)
install(TARGETS dicraster-verify RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
