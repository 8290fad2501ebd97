// seamgen_prefold IN.sgw OUT.bin: the folded attention weights of a model
// (fold_weights: the shape -> vertex projections and the point score matrix,
// packed, and the score bias), in the prepacked sidecar format, made at build
// time for the embedded default model so that a process reads them in place
// (Model::folded, ModelOptions::prefolded). This tool links the engine
// without them, so its own Model folds at run time.
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "model/folded_weights.h"
#include "model/model.h"
#include "seamgen/prepacked.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: seamgen_prefold IN.sgw OUT.bin\n");
    return 2;
  }
  try {
    const auto model = seamgen::Model::load(argv[1]);
    const auto folded = seamgen::fold_weights(*model);
    const std::string blob =
        seamgen::weights::write_prepacked(seamgen::prefolded_entries(*folded), model->file_checksum());
    std::ofstream out(argv[2], std::ios::binary | std::ios::trunc);
    out.write(blob.data(), static_cast<std::streamsize>(blob.size()));
    if (!out.flush()) {
      std::fprintf(stderr, "seamgen_prefold: cannot write %s\n", argv[2]);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seamgen_prefold: %s\n", e.what());
    return 1;
  }
  return 0;
}
