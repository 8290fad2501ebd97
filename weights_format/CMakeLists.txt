# Weights file format: spec (SPEC.md), C++ reader, Python writer/reader.
add_library(seamgen_weights STATIC
  src/reader.cc
  src/convert.cc
  src/describe.cc
  src/prepacked.cc)
target_include_directories(seamgen_weights PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(seamgen_weights PUBLIC cxx_std_20)
target_link_libraries(seamgen_weights PRIVATE seamgen_options)

# Build-time check of the embedded default model (engine/CMakeLists.txt).
add_executable(seamgen_weights_verify src/verify_main.cc)
target_link_libraries(seamgen_weights_verify PRIVATE seamgen_weights seamgen_options)

# Build-time packing of the embedded default model (seamgen/prepacked.h).
add_executable(seamgen_prepack src/prepack_main.cc)
target_link_libraries(seamgen_prepack PRIVATE seamgen_weights seamgen_kernels seamgen_options)
