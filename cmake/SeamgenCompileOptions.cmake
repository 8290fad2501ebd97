# Compile options shared by every seamgen target. No global -march: Highway
# compiles each kernel for several x86 targets and dispatches at run time.
add_library(seamgen_options INTERFACE)
target_compile_options(seamgen_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>)

# SEAMGEN_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on every
# target of the project (libraries, CLI, tests, benches), any UB report fatal.
# cmake/sanitize.sh builds and runs the CI subset with it (build-asan).
option(SEAMGEN_SANITIZE "Build with -fsanitize=address,undefined (CI: cmake/sanitize.sh)" OFF)
if(SEAMGEN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
