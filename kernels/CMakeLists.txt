# SIMD kernels (Highway, dynamic dispatch). Filled in by the kernels work.
add_library(seamgen_kernels INTERFACE)
