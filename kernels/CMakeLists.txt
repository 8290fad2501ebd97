# seamgen_kernels: model-agnostic SIMD kernels on Google Highway.
#
# simd.cc is compiled once per Highway target (foreach_target.h) and the
# public entry points dispatch at run time (HWY_DYNAMIC_DISPATCH); no -march.
# reference.cc holds the plain scalar references; it is compiled with the
# auto-vectoriser off so benchmark ratios compare SIMD against honest scalar.
add_library(seamgen_kernels STATIC
  src/simd.cc
  src/reference.cc
)
target_include_directories(seamgen_kernels
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seamgen_kernels
  PUBLIC hwy::hwy hwy::hwy_contrib
  PRIVATE seamgen_options)
set_source_files_properties(src/reference.cc PROPERTIES
  COMPILE_OPTIONS "-fno-tree-vectorize;-fno-tree-slp-vectorize")
