// seamgen_prepack IN.sgw OUT.bin: the prepacked sidecar of a weights file
// (seamgen/prepacked.h), made at build time for the embedded default model.
// Every 2-D tensor named "*.weight" is packed as kernels::PackedMatrix does
// (f32 panels; bf16 tensors also their interleaved bf16 panels and their
// bf16 pairs, which the encoder's products read on CPUs with AVX512-BF16:
// packing those took a fifth of a small cut there), the entries a process
// reads first (below); the engine uses an entry only where it packs that
// very tensor, unconverted.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "seamgen/kernels/kernels.h"
#include "seamgen/prepacked.h"
#include "seamgen/weights.h"

int main(int argc, char** argv) {
  namespace wf = seamgen::weights;
  namespace k = seamgen::kernels;
  if (argc != 3) {
    std::fprintf(stderr, "usage: seamgen_prepack IN.sgw OUT.bin\n");
    return 2;
  }
  auto f = wf::WeightsFile::open(argv[1]);
  if (!f.ok()) {
    std::fprintf(stderr, "seamgen_prepack: %s: %s\n", argv[1], f.status().message().c_str());
    return 1;
  }
  using Item = wf::PrepackedEntry;
  std::vector<Item> items;
  for (const wf::TensorView& t : f->tensors()) {
    if (t.shape.size() != 2 || t.name.size() < 7 || t.name.compare(t.name.size() - 7, 7, ".weight") != 0) continue;
    if (t.dtype != wf::DType::bf16 && t.dtype != wf::DType::f32) continue;
    const size_t n = static_cast<size_t>(t.shape[0]), kk = static_cast<size_t>(t.shape[1]);
    const bool b16 = t.dtype == wf::DType::bf16;
    // pack_lazy makes every layout it is asked for, whatever this CPU has.
    const k::PackedMatrix P = b16 ? k::PackedMatrix::pack_lazy(static_cast<const k::bf16*>(t.data), n, kk)
                                  : k::PackedMatrix::pack_lazy(static_cast<const float*>(t.data), n, kk);
    const size_t panel = (n + k::kPackedPanel - 1) / k::kPackedPanel * kk * k::kPackedPanel;
    const char* f32 = reinterpret_cast<const char*>(P.f32());
    items.push_back({std::string(t.name), 0, n, kk, std::vector<char>(f32, f32 + panel * 4)});
    if (b16) {
      const char* h = reinterpret_cast<const char*>(P.b16());
      items.push_back({std::string(t.name), 1, n, kk, std::vector<char>(h, h + panel * 2)});
      const char* q = reinterpret_cast<const char*>(P.pairs());
      items.push_back({std::string(t.name), 2, n, kk, std::vector<char>(q, q + k::pairs_elems(n, kk) * 2)});
    }
  }
  // Grouped by what a process reads, in tensor order within a group. With
  // the default settings a decoder step reads the bf16 panels of the
  // matrices it multiplies each step (the decoder layers' but their
  // cross-attention keys and values, made once per part by a product over
  // the encoder's outputs, and the pointer cue's query), and every other
  // product the pairs (with vdpbf16ps) or the f32 panels (without). Those
  // entries are marked (PrepackedEntry::reads) and lie together, pairs,
  // bf16 panels, f32 panels, so that either CPU's reads are one run of
  // bytes (the CLI keeps that run on huge pages); the rest follow. The order
  // only decides where bytes lie: the engine finds every entry by name.
  auto step_matrix = [](const std::string& name) {
    return (name.rfind("dec.", 0) == 0 && name.find(".cross_attn.kv.") == std::string::npos) ||
           name == "cue_q.weight";
  };
  for (Item& it : items) {
    const bool step = step_matrix(it.name);
    if (it.layout == 1 && step) it.reads = wf::kReadsWithDot | wf::kReadsWithoutDot;
    if (it.layout == 2 && !step) it.reads = wf::kReadsWithDot;
    if (it.layout == 0 && !step) it.reads = wf::kReadsWithoutDot;
  }
  auto rank = [](const Item& it) {
    const int by_layout = it.layout == 2 ? 0 : it.layout == 1 ? 1 : 2;
    return it.reads != 0 ? by_layout : 3 + by_layout;
  };
  std::stable_sort(items.begin(), items.end(), [&](const Item& a, const Item& b) { return rank(a) < rank(b); });
  const std::string blob = wf::write_prepacked(items, f->checksum());
  std::ofstream out(argv[2], std::ios::binary | std::ios::trunc);
  out.write(blob.data(), static_cast<std::streamsize>(blob.size()));
  if (!out.flush()) {
    std::fprintf(stderr, "seamgen_prepack: cannot write %s\n", argv[2]);
    return 1;
  }
  return 0;
}
