// The pipeline of `seamgen cut` as one function, shared by `seamgen cut`
// (cmd_cut.cc, where it is defined) and `seamgen batch` (cmd_batch.cc):
// load → cut (the public API's FileCut / GltfCut: repair → seams → atlas →
// metrics) → the output files' bytes.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

// The options of `seamgen cut`; batch fills the same struct per file.
struct CutArgs {
  std::string input;
  std::string output;
  std::string seams_out, report_out, preview_out, parts_out, seams_from;
  std::string weights;          // "" = the embedded default model
  uint64_t seed = 0;
  double temperature = api::CutOptions{}.temperature;
  bool greedy = false;
  bool bf16_encoder = true;     // EngineOptions::bf16_encoder (--f32-encoder clears it)
  int threads = 0;
  int max_patch_tris = api::CutOptions{}.max_patch_tris;  // parts above it are decoded in patches
  bool uv_seams = false;
  std::string keep_seams, forbid_seams;  // seams JSON files (one mesh's vertex ids)
  double keep_sharp = 0;        // degrees; 0 = off
  int up_axis = -1;             // --up: the preview's up axis (-1 by the format, 0 x, 1 y, 2 z)
  double merge_slivers = 0;     // --merge-slivers C (0 = off)
  int merge_tiny = api::CutOptions{}.merge_tiny;  // --merge-tiny N (0 = off)
  int pack_splits = api::CutOptions{}.pack_splits;  // --pack-splits N
  bool straighten_strips = api::CutOptions{}.straighten_strips;  // --straighten-strips 0|1
  int candidates = 1;           // --candidates K (best of K seam sets per part; 1 = off)
  int flatten_iterations = api::CutOptions{}.flatten_iterations;  // --flatten-iterations N
  double max_stretch = api::CutOptions{}.max_stretch;             // --max-stretch S
  int resolution = 0;           // --resolution PX (with --padding: the margin in texels)
  int padding = -1;             // --padding PX (-1 = not given)
  bool rotate_charts = true;    // --no-rotate clears it
  double texel_density = 0;     // --texel-density T (texels per unit, with --resolution)
  double uv_scale = 0;          // from --texel-density / --resolution (0 = fit)
  bool keep_uv_seams = false;
  double margin = api::CutOptions{}.margin;
  double weld = api::CutOptions{}.weld_tolerance;
  double uv_tol = api::CutOptions{}.uv_tolerance;
  bool quiet = false;
  int uv_set = 0;               // glTF input: TEXCOORD set of the new UVs (GltfCutOptions::uv_set)
  bool shared_atlas = true;     // glTF input: meshes sharing a material share an atlas (--atlas-per-mesh clears it)
};

// What one run of the pipeline made. Nothing is written yet.
struct CutResult {
  std::vector<std::pair<std::string, std::string>> outputs;  // (path, bytes) for every output CutArgs names
  api::FileCutSummary summary;  // repairs, seams, charts, metrics (totals over a glTF asset's meshes)
};

// Runs the whole pipeline on a.input and returns every output's bytes;
// writes nothing, prints nothing. Throws std::exception on failure. Safe to
// call from several threads at once: the mesh readers are serialised inside
// the API, and every --weights file is loaded once into an Engine shared
// read-only by all threads.
CutResult cut_pipeline(const CutArgs& a);

// The packing options shared by cut and batch: --resolution PX --padding PX
// (the gap between charts and to the border, in texels of a PX x PX
// texture: margin = padding / resolution) and --no-rotate.
void add_packing_options(CLI::App* cmd, CutArgs& a);
// After parsing: turns --resolution / --padding into the margin; throws
// CLI::ValidationError on a padding without a resolution or with --margin.
void resolve_packing_options(CLI::App* cmd, CutArgs& a);

// Refuses (throws) when an output of `a` names its input, its --seams-from
// or --weights file, or another of its outputs (check_outputs).
void check_cut_outputs(const CutArgs& a);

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
