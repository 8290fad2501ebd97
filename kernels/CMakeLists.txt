# seamgen_kernels: model-agnostic SIMD kernels on Google Highway.
#
# simd.cc is compiled once per Highway target (foreach_target.h) and the
# public entry points dispatch at run time (HWY_DYNAMIC_DISPATCH); no -march.
# reference.cc holds the plain scalar references; it is compiled with the
# auto-vectoriser off so benchmark ratios compare SIMD against honest scalar.
# hwy_runtime.cc defines the few functions of libhwy.so the kernels call, so
# Highway is used through its headers only and libhwy.so (whose static
# initialiser costs ~4 ms per process) is not linked (see that file).
add_library(seamgen_kernels STATIC
  src/simd.cc
  src/reference.cc
  src/hwy_runtime.cc
)
get_target_property(SEAMGEN_HWY_INCLUDES hwy::hwy INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(seamgen_kernels
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(seamgen_kernels SYSTEM PUBLIC ${SEAMGEN_HWY_INCLUDES})
target_link_libraries(seamgen_kernels PRIVATE seamgen_options)
set_source_files_properties(src/reference.cc PROPERTIES
  COMPILE_OPTIONS "-fno-tree-vectorize;-fno-tree-slp-vectorize")
