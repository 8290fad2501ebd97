cmake_minimum_required(VERSION 3.25)
project(seamgen VERSION 0.1.0 LANGUAGES C CXX)

# seamgen: learned UV seams and a valid UV atlas for low-poly meshes.
# Layout: apps/ -> engine/ -> kernels/ + weights_format/ (one-way deps).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(SEAMGEN_BUILD_TESTS "Build the Catch2 test suite" ON)
option(SEAMGEN_BUILD_BENCH "Build the Google Benchmark suite" ON)

include(SeamgenDependencies)
include(SeamgenCompileOptions)

add_subdirectory(kernels)
add_subdirectory(weights_format)
add_subdirectory(engine)
add_subdirectory(apps)

if(SEAMGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEAMGEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# `cpack -G DEB`: the Debian package seamgen (cmake/SeamgenPackaging.cmake).
include(SeamgenPackaging)
