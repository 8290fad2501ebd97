// `seamgen eval IN [--json] [-o OUT]`: the paper's UV metrics of any UV'd
// mesh (ours, an artist's, another tool's), through the public API's
// evaluate_file (seamgen_io.h); definitions in the engine's metrics.h.
#include <memory>

#include "commands.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

namespace {

struct EvalArgs {
  std::string input;
  std::string output = "-";
  bool json = false;
  bool per_chart = false;
  bool no_overlaps = false;
  double weld = api::EvalOptions{}.weld_tolerance;
  double uv_tol = api::EvalOptions{}.uv_tolerance;
  int uv_set = 0;  // glTF input: the TEXCOORD set measured
  std::string preview;  // --preview PNG ("" = none)
  int up_axis = -1;
};

void run_eval(const EvalArgs& a) {
  check_outputs({{"input file", a.input}}, {{"-o", a.output}, {"--preview", a.preview}});
  api::EvalOptions o;
  o.weld_tolerance = a.weld;
  o.uv_tolerance = a.uv_tol;
  o.overlaps = !a.no_overlaps;
  o.json = a.json;
  o.per_chart = a.per_chart;
  o.uv_set = a.uv_set;
  std::string text, png;
  throw_if_failed(api::evaluate_file(a.input, o, &text));
  if (!a.preview.empty()) {
    api::PreviewFileOptions po;
    po.weld_tolerance = a.weld;
    po.uv_tolerance = a.uv_tol;
    po.uv_set = a.uv_set;
    po.up_axis = a.up_axis;
    throw_if_failed(api::preview_file(a.input, po, &png));
  }
  // Everything is computed before anything is written.
  write_output(a.output, text);
  if (!a.preview.empty()) write_output(a.preview, png);
}

}  // namespace

void register_eval(CLI::App& root, Action& run) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand(
      "eval", "UV metrics of a mesh with UVs: distortion, angle preservation, charts, island compactness and "
              "convexity, seam length, boundary jaggedness, validity (flips, overlaps, non-disk charts)");
  cmd->add_option("input", args->input, "Mesh with UVs (.obj; also .ply with texcoords, .gltf/.glb)")->required();
  cmd->add_option("--uv-set", args->uv_set, "glTF input: the TEXCOORD set to measure")
      ->capture_default_str()
      ->check(CLI::Range(0, 31));
  cmd->add_flag("--json", args->json, "Print JSON instead of a table");
  cmd->add_flag("--per-chart", args->per_chart, "With --json: add the metrics of every chart");
  cmd->add_flag("--no-overlaps", args->no_overlaps, "Skip the UV overlap test");
  cmd->add_option("-o,--output", args->output, "Output file ('-' = stdout)")->capture_default_str();
  cmd->add_option("--preview", args->preview,
                  "Also write a preview PNG: four views with the UV seams and the UV layout (any UV'd mesh)");
  add_up_option(cmd, args->up_axis);
  cmd->add_option("--weld-tolerance", args->weld,
                  "Merge vertices closer than this fraction of the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--uv-tolerance", args->uv_tol, "UVs closer than this (relative to the UV extent) are equal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->callback([args, &run] { run = [args] { run_eval(*args); }; });
}

}  // namespace seamgen::cli
