// `seamgen seams IN [-o OUT.json]`: the seams of a mesh's existing UVs in
// ChainingSeams order, in the input file's own vertex ids.
#include <iostream>
#include <memory>

#include "commands.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

namespace {

struct SeamsArgs {
  std::string input;
  std::string output = "-";
  std::string parts;
  double weld = api::UvSeamsOptions{}.weld_tolerance;
  double uv_tol = api::UvSeamsOptions{}.uv_tolerance;
  bool quiet = false;
};

void run_seams(const SeamsArgs& a) {
  check_outputs({{"input file", a.input}}, {{"-o", a.output}, {"--parts", a.parts}});
  api::UvSeamsOptions o;
  o.weld_tolerance = a.weld;
  o.uv_tolerance = a.uv_tol;
  o.parts = !a.parts.empty();
  api::UvSeams s;
  throw_if_failed(api::uv_seams_file(a.input, o, &s));
  if (!a.parts.empty()) write_output(a.parts, s.parts_json);
  write_output(a.output, s.seams_json);
  if (!a.quiet) {
    std::cerr << "seamgen: " << a.input << ": " << s.repairs << "\n";
    std::cerr << "seamgen: " << s.seam_edges << " seam edges in " << s.chains << " chains (" << s.loops
              << " loops)" << (a.output == "-" ? "" : " -> " + a.output) << "\n";
  }
}

}  // namespace

void register_seams(CLI::App& root, Action& run) {
  auto args = std::make_shared<SeamsArgs>();
  CLI::App* cmd = root.add_subcommand(
      "seams", "Seams of a mesh's existing UVs (edges whose two faces disagree on a UV), as ChainingSeams JSON");
  cmd->add_option("input", args->input, "Mesh with UVs (.obj; also .ply with texcoords)")->required();
  cmd->add_option("-o,--output", args->output, "Output JSON file ('-' = stdout)")->capture_default_str();
  cmd->add_option("--parts", args->parts,
                  "Also write the loop-induced part segmentation (part id per input face) as JSON");
  cmd->add_option("--weld-tolerance", args->weld,
                  "Merge vertices closer than this fraction of the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--uv-tolerance", args->uv_tol, "UVs closer than this (relative to the UV extent) are equal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->callback([args, &run] { run = [args] { run_seams(*args); }; });
}

}  // namespace seamgen::cli
