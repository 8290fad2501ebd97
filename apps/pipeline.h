// The pipeline of `seamgen cut` as one function, shared by `seamgen cut`
// (cmd_cut.cc, where it is defined) and `seamgen batch` (cmd_batch.cc):
// load → repair → seams → atlas → metrics → the output files' bytes.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "seamgen/atlas.h"
#include "seamgen/generate.h"
#include "seamgen/mesh.h"

namespace seamgen::cli {

// The options of `seamgen cut`; batch fills the same struct per file.
struct CutArgs {
  std::string input;
  std::string output;
  std::string seams_out, report_out, preview_out, parts_out, seams_from;
  std::string weights;          // "" = the embedded default model
  uint64_t seed = 0;
  double temperature = 0.1;
  bool greedy = false;
  int threads = 0;
  int max_patch_tris = GenerateOptions{}.max_patch_tris;  // parts above it are decoded in patches
  bool uv_seams = false;
  double margin = AtlasOptions{}.margin;
  double weld = BuildOptions{}.weld_tolerance;
  double uv_tol = 1e-5;
  bool quiet = false;
  int uv_set = 0;               // glTF input: TEXCOORD set of the new UVs (gltf_io.h)
};

// What one run of the pipeline made. Nothing is written yet.
struct CutResult {
  std::vector<std::pair<std::string, std::string>> outputs;  // (path, bytes) for every output CutArgs names
  RepairReport repairs;
  std::string seam_source;       // "model", "uv" or the --seams-from path
  size_t seam_edges = 0;         // the seams the atlas started from
  size_t final_seam_edges = 0;   // after the atlas added its cuts
  int charts = 0;
  int added_edges = 0;           // disk + boundary + stretch cuts the atlas added
  size_t triangles = 0;          // of the repaired mesh
  double distortion = 0, angle_preservation = 0;
  bool valid = false;            // UvMetrics::valid() of the result
  std::string validity;          // validity_summary()
};

// Runs the whole pipeline on a.input and returns every output's bytes;
// writes nothing, prints nothing. Throws seamgen::Error (or another
// std::exception) on failure. Safe to call from several threads at once: the
// mesh readers (OpenMesh's are not thread-safe) are serialised inside, the
// model is shared read-only and every thread decodes with its own Session.
CutResult cut_pipeline(const CutArgs& a);

// Checks that every output's folder exists, then writes each output
// atomically (write_output): an error leaves no partial file behind.
void write_cut_outputs(const CutResult& r);

// `seamgen batch` (cmd_batch.cc).
void register_batch(CLI::App& root, Action& run);

// Thrown by an action that finished its work but must exit non-zero
// (main() returns `code` without printing an error line).
struct ExitStatus {
  int code;
};

}  // namespace seamgen::cli
