// `seamgen seams IN [-o OUT.json]`: the seams of a mesh's existing UVs in
// ChainingSeams order, in the input file's own vertex ids.
#include <algorithm>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "seamgen/error.h"
#include "seamgen/mesh.h"
#include "seamgen/seams.h"

namespace seamgen::cli {

namespace {

struct SeamsArgs {
  std::string input;
  std::string output = "-";
  std::string parts;
  double weld = BuildOptions{}.weld_tolerance;
  double uv_tol = 1e-5;
  bool quiet = false;
};

void run_seams(const SeamsArgs& a) {
  const InputMesh in = load_mesh(a.input);
  BuildOptions opt;
  opt.weld_tolerance = a.weld;
  RepairReport rep;
  const Mesh mesh = build_mesh(in, opt, &rep);
  if (!mesh.has_uv) throw Error(ErrorCode::kInvalidMesh, a.input + ": the mesh has no texture coordinates");
  const std::vector<int> seams = seam_edges_from_uv(mesh, a.uv_tol);
  const std::vector<Chain> chains = chaining_seams(mesh, seams);

  // Report in the input's ids (a welded vertex is named by its lowest id).
  nlohmann::json j = seams_json(mesh, seams, chains);
  std::vector<int> comp;
  j["mesh"] = {{"file", a.input},
               {"vertices", mesh.num_vertices()},
               {"triangles", mesh.num_tris()},
               {"edges", mesh.edges.size()},
               {"components", connected_components(mesh, comp)},
               {"repairs", repair_report_json(rep)}};
  if (!a.parts.empty()) {
    nlohmann::json p = parts_json(in, mesh, chains);
    p["chains"] = j["chains"];
    write_output(a.parts, p.dump() + "\n");
  }
  write_output(a.output, j.dump() + "\n");
  if (!a.quiet) {
    std::cerr << "seamgen: " << a.input << ": " << rep.summary() << "\n";
    std::cerr << "seamgen: " << seams.size() << " seam edges in " << chains.size() << " chains ("
              << std::count_if(chains.begin(), chains.end(), [](const Chain& c) { return c.loop; })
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
