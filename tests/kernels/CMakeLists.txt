# Kernel tests: every kernel on every compiled SIMD target vs the scalar
# reference.
seamgen_add_test(test_kernels SOURCES test_kernels.cc LIBS seamgen_kernels)

# kernels/src/hwy_runtime.cc (seamgen's own definitions of the libhwy.so
# functions the dispatch calls) against libhwy.so itself, dlopen'ed.
seamgen_add_test(test_hwy_runtime SOURCES test_hwy_runtime.cc LIBS seamgen_kernels ${CMAKE_DL_LIBS})
