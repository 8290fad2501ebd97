# Weights file format: spec, C++ reader, Python writer.
add_library(seamgen_weights INTERFACE)
