// seamgen_weights_verify FILE STAMP: the build-time check of the weights
// file embedded as the default model (engine/CMakeLists.txt). Reads FILE in
// full (header, checksum, metadata, tensor table) and writes STAMP with its
// checksum; on any error prints it and exits 1, so the build stops. The
// engine then skips the checksum of the embedded copy at run time.
#include <cstdio>
#include <fstream>

#include "seamgen/weights.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: seamgen_weights_verify FILE STAMP\n");
    return 2;
  }
  auto f = seamgen::weights::WeightsFile::open(argv[1]);
  if (!f.ok()) {
    std::fprintf(stderr, "seamgen_weights_verify: %s: %s\n", argv[1], f.status().message().c_str());
    return 1;
  }
  std::ofstream out(argv[2], std::ios::trunc);
  out << argv[1] << ": verified, " << f->tensors().size() << " tensors\n";
  if (!out.flush()) {
    std::fprintf(stderr, "seamgen_weights_verify: cannot write %s\n", argv[2]);
    return 1;
  }
  return 0;
}
