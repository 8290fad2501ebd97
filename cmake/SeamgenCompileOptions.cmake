# Compile options shared by every seamgen target. No global -march: Highway
# compiles each kernel for several x86 targets and dispatches at run time.
add_library(seamgen_options INTERFACE)
target_compile_options(seamgen_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>)
