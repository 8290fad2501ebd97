// libFuzzer target: arbitrary bytes as a .stl file through load_mesh + build_mesh.
#include "fuzz_mesh_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  seamgen_fuzz::load_and_build(data, size, ".stl");
  return 0;
}
