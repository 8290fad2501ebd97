// `seamgen eval IN [--json] [-o OUT]`: the paper's UV metrics of any UV'd
// mesh (ours, an artist's, another tool's); definitions in metrics.h.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "seamgen/error.h"
#include "seamgen/gltf_io.h"
#include "seamgen/mesh.h"
#include "seamgen/metrics.h"

namespace seamgen::cli {

nlohmann::json metrics_json(const UvMetrics& m, bool per_chart) {
  nlohmann::json j = {
      {"triangles", m.triangles},
      {"charts", m.charts},
      {"distortion", m.distortion},
      {"angle_preservation", m.angle_preservation},
      {"compactness", m.compactness},
      {"convexity", m.convexity},
      {"seam_edges", m.seam_edges},
      {"seam_length", m.seam_length},
      {"surface_area", m.surface_area},
      {"seam_length_per_area", m.seam_length_per_area},
      {"seam_length_per_sqrt_area", m.seam_length_per_sqrt_area},
      {"boundary_loops", m.boundary_loops},
      {"jaggedness", m.jaggedness},
      {"boundary_turning", m.boundary_turning},
      {"validity",
       {{"valid", m.valid()},
        {"faces_without_uv", m.faces_without_uv},
        {"zero_area_uv", m.zero_area_uv},
        {"flipped", m.flipped},
        {"overlap_pairs", m.overlap_pairs},
        {"overlap_pairs_within_charts", m.overlap_pairs_within},
        {"overlap_pairs_across_charts", m.overlap_pairs_across},
        {"overlapping_triangles", m.overlapping_triangles},
        {"overlap_area", m.overlap_area},
        {"non_disk_charts", m.non_disk_charts}}}};
  if (per_chart) {
    nlohmann::json charts = nlohmann::json::array();
    for (const ChartMetrics& c : m.per_chart)
      charts.push_back({{"triangles", c.triangles},
                        {"uv_area", c.uv_area},
                        {"area_3d", c.area_3d},
                        {"perimeter", c.perimeter},
                        {"compactness", c.compactness},
                        {"convexity", c.convexity},
                        {"boundary_loops", c.boundary_loops},
                        {"euler", c.euler},
                        {"disk", c.disk}});
    j["per_chart"] = charts;
  }
  return j;
}

std::string validity_summary(const UvMetrics& m) {
  if (m.valid())
    return m.non_disk_charts ? "valid (" + std::to_string(m.non_disk_charts) + " charts keep holes)" : "valid";
  std::string s = "not valid:";
  auto add = [&](long n, const char* what) {
    if (n) s += " " + std::to_string(n) + " " + what + ",";
  };
  add(m.faces_without_uv, "triangles without UV");
  add(m.zero_area_uv, "zero-area UV triangles");
  add(m.flipped, "flipped");
  add(m.overlap_pairs, "overlapping pairs");
  add(m.non_disk_charts, "non-disk charts");
  s.pop_back();
  return s;
}

std::string metrics_table(const UvMetrics& m) {
  std::ostringstream o;
  auto row = [&](const char* name, const std::string& value, const char* note) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-28s %-12s %s\n", name, value.c_str(), note);
    o << buf;
  };
  auto num = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", x);
    return std::string(b);
  };
  auto cnt = [](long x) { return std::to_string(x); };
  row("triangles", cnt(m.triangles), "");
  row("charts", cnt(m.charts), "UV islands");
  row("distortion", num(m.distortion), "area, PartUV (1 = ideal, lower is better)");
  row("angle preservation", num(m.angle_preservation), "1 - median |cos(Pu,Pv)| (1 = conformal)");
  row("island compactness", num(m.compactness), "4*pi*A/P^2, mean over charts (higher is better)");
  row("island convexity", num(m.convexity), "A / hull area, mean over charts (higher is better)");
  row("seam edges", cnt(m.seam_edges), "");
  row("seam length / area", num(m.seam_length_per_area), "L/A, mesh scaled to the [-1,1] box");
  row("seam length / sqrt(area)", num(m.seam_length_per_sqrt_area), "L/sqrt(A), scale-free");
  row("boundary loops", cnt(m.boundary_loops), "");
  row("jaggedness", num(m.jaggedness), "mean turning per sample, 64 per loop (lower is smoother)");
  row("boundary turning", num(m.boundary_turning), "per loop, sum|turn| / 2pi (1 = convex)");
  o << "  validity: " << validity_summary(m) << "\n";
  row("faces without UV", cnt(m.faces_without_uv), "");
  row("zero-area UV triangles", cnt(m.zero_area_uv), "");
  row("flipped UV triangles", cnt(m.flipped), "against their chart's majority");
  row("overlapping pairs", cnt(m.overlap_pairs),
      ("(" + std::to_string(m.overlap_pairs_within) + " within charts, " + std::to_string(m.overlap_pairs_across) +
       " across)")
          .c_str());
  row("overlap area", num(m.overlap_area), "fraction of the UV area");
  row("non-disk charts", cnt(m.non_disk_charts), "Euler characteristic != 1 or not one boundary loop");
  return o.str();
}

namespace {

struct EvalArgs {
  std::string input;
  std::string output = "-";
  bool json = false;
  bool per_chart = false;
  bool no_overlaps = false;
  double weld = BuildOptions{}.weld_tolerance;
  double uv_tol = 1e-5;
  int uv_set = 0;  // glTF input: the TEXCOORD set measured
};

// glTF input (gltf_io.h): the metrics of each glTF mesh's own UV set (each
// mesh has its own [0,1] square, so meshes are measured one by one).
void run_eval_gltf(const EvalArgs& a) {
  const GltfAsset asset = GltfAsset::read(a.input, a.uv_set);
  const std::string set = "TEXCOORD_" + std::to_string(a.uv_set);
  nlohmann::json meshes = nlohmann::json::array();
  std::ostringstream o;
  o << "seamgen eval: " << a.input << " (" << set << ")\n";
  size_t measured = 0;
  for (const GltfMesh& gm : asset.meshes()) {
    const std::string label = "mesh " + std::to_string(gm.mesh) + (gm.name.empty() ? "" : " \"" + gm.name + "\"");
    if (!gm.soup.has_uv) {
      meshes.push_back({{"mesh", gm.mesh}, {"name", gm.name}, {"has_uv", false}});
      o << "\n" << label << ": no " << set << "\n";
      continue;
    }
    BuildOptions opt;
    opt.weld_tolerance = a.weld;
    RepairReport rep;
    const Mesh mesh = build_mesh(gm.soup, opt, &rep);
    MetricsOptions mo;
    mo.uv_tolerance = a.uv_tol;
    mo.overlaps = !a.no_overlaps;
    const UvMetrics m = compute_metrics(mesh, mo);
    size_t without = 0;
    for (size_t f = 0; f < gm.soup.num_faces(); ++f)
      for (uint32_t c = gm.soup.face_offsets[f]; c < gm.soup.face_offsets[f + 1]; ++c)
        if (!gm.soup.corner_has_uv[c]) {
          ++without;
          break;
        }
    ++measured;
    meshes.push_back({{"mesh", gm.mesh},
                      {"name", gm.name},
                      {"has_uv", true},
                      {"input_faces", gm.soup.num_faces()},
                      {"input_faces_without_uv", without},
                      {"repairs", repair_report_json(rep)},
                      {"metrics", metrics_json(m, a.per_chart)}});
    o << "\n" << label << "\n  " << rep.summary() << "\n  input faces without UV: " << without << " of "
      << gm.soup.num_faces() << "\n" << metrics_table(m);
  }
  if (!measured) throw Error(ErrorCode::kInvalidMesh, a.input + ": no mesh has " + set);
  if (a.json) {
    write_output(a.output, nlohmann::json({{"file", a.input}, {"uv_set", a.uv_set}, {"meshes", meshes}}).dump(2) + "\n");
    return;
  }
  write_output(a.output, o.str());
}

void run_eval(const EvalArgs& a) {
  if (is_gltf_path(a.input)) return run_eval_gltf(a);
  const InputMesh in = load_mesh(a.input);
  if (!in.has_uv) throw Error(ErrorCode::kInvalidMesh, a.input + ": the mesh has no texture coordinates");
  BuildOptions opt;
  opt.weld_tolerance = a.weld;
  RepairReport rep;
  const Mesh mesh = build_mesh(in, opt, &rep);
  MetricsOptions mo;
  mo.uv_tolerance = a.uv_tol;
  mo.overlaps = !a.no_overlaps;
  const UvMetrics m = compute_metrics(mesh, mo);
  size_t input_faces_without_uv = 0;
  for (size_t f = 0; f < in.num_faces(); ++f)
    for (uint32_t c = in.face_offsets[f]; c < in.face_offsets[f + 1]; ++c)
      if (!in.corner_has_uv[c]) {
        ++input_faces_without_uv;
        break;
      }
  if (a.json) {
    nlohmann::json j;
    j["file"] = a.input;
    j["input_faces"] = in.num_faces();
    j["input_faces_without_uv"] = input_faces_without_uv;
    j["repairs"] = repair_report_json(rep);
    j["metrics"] = metrics_json(m, a.per_chart);
    write_output(a.output, j.dump(2) + "\n");
    return;
  }
  std::ostringstream o;
  o << "seamgen eval: " << a.input << "\n";
  o << "  " << rep.summary() << "\n";
  o << "  input faces without UV: " << input_faces_without_uv << " of " << in.num_faces() << "\n";
  o << metrics_table(m);
  write_output(a.output, o.str());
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
