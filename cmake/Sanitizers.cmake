# Sanitizer and fuzzing builds, included last from the top-level CMakeLists.txt.
#
#   -DDICRASTER_SANITIZE=address,undefined   ASan + UBSan (GCC or clang): `make sanitize`
#   -DDICRASTER_SANITIZE=thread              TSan: `make tsan`
#   -DDICRASTER_FUZZ=ON (clang only)         libFuzzer harnesses in Testing/Fuzz: `make fuzz`
#
# It is included last, after every target exists, because the top-level file may gain only this
# one line: add_compile_options() would reach only targets created after it, so the flags are
# added to each target found under the source tree instead. Every C/C++ target gets them (Core,
# tests, the VTK module and its Python wrapping), since a sanitizer sees a bug only in code it
# instrumented, and ASan and TSan need the executable itself linked with the runtime.

set(DICRASTER_SANITIZE "" CACHE STRING
  "Comma-separated -fsanitize= list for every C/C++ target (address,undefined or thread); empty: none")
option(DICRASTER_FUZZ "Build the libFuzzer harnesses of Testing/Fuzz (needs clang)" OFF)

if(DICRASTER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DICRASTER_FUZZ needs clang (libFuzzer); configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT DICRASTER_SANITIZE)
    set(DICRASTER_SANITIZE "address,undefined")
  endif()
endif()

# Testing/Fuzz holds both the libFuzzer executables (DICRASTER_FUZZ with clang only) and their
# replay tests, plain executables that every build compiles so that `make test` replays the seed
# corpus and the regressions with GCC alone. It belongs in Testing/CMakeLists.txt; it is added here
# only because that file has another owner.
if(DICRASTER_BUILD_TESTING OR DICRASTER_FUZZ)
  add_subdirectory(Testing/Fuzz)
endif()

if(NOT DICRASTER_SANITIZE)
  return()
endif()

if(DICRASTER_SANITIZE MATCHES "thread" AND DICRASTER_SANITIZE MATCHES "address")
  message(FATAL_ERROR "DICRASTER_SANITIZE: thread and address cannot be combined")
endif()

set(_dicraster_san_compile -fsanitize=${DICRASTER_SANITIZE} -fno-omit-frame-pointer)
set(_dicraster_san_link -fsanitize=${DICRASTER_SANITIZE})
if(DICRASTER_SANITIZE MATCHES "undefined" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Clang's `undefined` group includes float-cast-overflow, GCC's does not; a rasteriser turns
  # doubles from the scene into pixel and tile indices, where a NaN or a huge value cast to int is
  # exactly the undefined behaviour to catch.
  list(APPEND _dicraster_san_compile -fsanitize=float-cast-overflow)
  list(APPEND _dicraster_san_link -fsanitize=float-cast-overflow)
endif()
if(DICRASTER_SANITIZE MATCHES "address")
  # libstdc++'s checked operator[] / front() / back(): an out-of-range index into a std::vector
  # that still lands inside its capacity is invisible to ASan.
  list(APPEND _dicraster_san_compile -D_GLIBCXX_ASSERTIONS)
endif()
if(DICRASTER_FUZZ)
  # Coverage instrumentation for libFuzzer in every library; the harness executables add
  # -fsanitize=fuzzer themselves (which brings libFuzzer's main()).
  list(APPEND _dicraster_san_compile -fsanitize=fuzzer-no-link)
endif()

function(_dicraster_targets_under dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _dicraster_targets_under("${sub}" sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

_dicraster_targets_under("${PROJECT_SOURCE_DIR}" _dicraster_all_targets)
set(_dicraster_sanitized "")
foreach(target IN LISTS _dicraster_all_targets)
  get_target_property(type ${target} TYPE)
  get_target_property(imported ${target} IMPORTED)
  if(imported OR NOT type MATCHES "^(EXECUTABLE|SHARED_LIBRARY|MODULE_LIBRARY|STATIC_LIBRARY|OBJECT_LIBRARY)$")
    continue()
  endif()
  target_compile_options(${target} PRIVATE
    "$<$<COMPILE_LANGUAGE:C,CXX>:${_dicraster_san_compile}>")
  if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY)$")
    target_link_options(${target} PRIVATE ${_dicraster_san_link})
  endif()
  list(APPEND _dicraster_sanitized ${target})
endforeach()
list(LENGTH _dicraster_sanitized _dicraster_count)
message(STATUS "DICRaster: -fsanitize=${DICRASTER_SANITIZE} on ${_dicraster_count} targets")
