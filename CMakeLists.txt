cmake_minimum_required(VERSION 3.25)
project(htmsph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code, so that the installed static libraries link into shared objects
# (the Python module, an embedding program's plug-in).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HTMSPH_WERROR "Treat warnings as errors" OFF)
option(HTMSPH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HTMSPH_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(HTMSPH_NATIVE "Compile for the host CPU (-march=native)" ON)
option(HTMSPH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the fuzz preset)" OFF)
option(HTMSPH_LONG_TESTS "Register the long tests: validations, the paper's cases, the command line, embedding (off in the asan preset)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HtmsphHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(xsimd REQUIRED)
# Debian's xsimd 8 package names an `xtl` link target that nothing defines; xsimd needs
# none of xtl for what htmsph uses, so an empty target stands in for it.
if(NOT TARGET xtl)
  add_library(xtl INTERFACE IMPORTED GLOBAL)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(tools/htmsph)

if(HTMSPH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HTMSPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HTMSPH_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  add_subdirectory(tests/fuzz)
endif()
if(HTMSPH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  if(NOT HTMSPH_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(bench)
endif()
# After enable_testing(), so that the module's test is registered.
add_subdirectory(python)   # the Python module, where pybind11 is found
include(HtmsphInstall)     # cmake --install: headers, libraries, the htmsph package
