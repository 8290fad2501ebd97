# Kernel tests: every kernel on every compiled SIMD target vs the scalar
# reference.
seamgen_add_test(test_kernels SOURCES test_kernels.cc LIBS seamgen_kernels)
