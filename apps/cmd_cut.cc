// `seamgen cut IN -o OUT.obj [...]`: seams → a valid UV atlas → the mesh
// written back with UVs, plus optional seams JSON, report JSON (repairs,
// atlas report, metrics of the result), loop-induced parts and a preview.
//
// Seams come from the learned model (the embedded default, or --weights),
// decoded per part with --seed / --temperature / --greedy; or from
// --seams-from (the JSON `seamgen seams` writes, or {"chains": [[v, ...]]}),
// in the input file's vertex ids; or, with --uv-seams, from the mesh's own
// UVs.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include "commands.h"
#include "pipeline.h"
#include "seamgen/atlas.h"
#include "seamgen/generate.h"
#include "seamgen/error.h"
#include "seamgen/gltf_io.h"
#include "seamgen/mesh.h"
#include "seamgen/metrics.h"
#include "seamgen/obj_writer.h"
#include "seamgen/preview.h"
#include "seamgen/seams.h"

namespace seamgen::cli {

nlohmann::json repair_report_json(const RepairReport& r) {
  return {{"input_vertices", r.input_vertices},
          {"input_faces", r.input_faces},
          {"unreferenced_vertices", r.unreferenced_vertices},
          {"welded_vertices", r.welded_vertices},
          {"polygons_triangulated", r.polygons_triangulated},
          {"degenerate_faces", r.degenerate_faces},
          {"duplicate_faces", r.duplicate_faces},
          {"double_sided_faces", r.double_sided_faces},
          {"flipped_faces", r.flipped_faces},
          {"nonmanifold_edges", r.nonmanifold_edges},
          {"split_vertices", r.split_vertices},
          {"detached_faces", r.detached_faces},
          {"triangles", r.triangles}};
}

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

nlohmann::json parts_json(const InputMesh& in, const Mesh& mesh, const std::vector<Chain>& chains) {
  const PartSegmentation ps = loop_parts(mesh, chains);
  const std::vector<int> face_part = input_face_values(in, mesh, ps.tri_part);
  std::vector<double> area(ps.num_parts, 0.0);
  std::vector<int> tris(ps.num_parts, 0), faces(ps.num_parts, 0);
  for (size_t t = 0; t < mesh.num_tris(); ++t) {
    area[ps.tri_part[t]] += triangle_area(mesh, static_cast<int>(t));
    ++tris[ps.tri_part[t]];
  }
  for (int p : face_part)
    if (p >= 0) ++faces[p];
  nlohmann::json parts = nlohmann::json::array();
  for (int p = 0; p < ps.num_parts; ++p)
    parts.push_back({{"id", p},
                     {"created_by_chain", ps.created_by[p]},
                     {"input_faces", faces[p]},
                     {"triangles", tris[p]},
                     {"area", area[p]}});
  int loops = 0;
  for (const Chain& c : chains) loops += c.loop;
  return {{"num_parts", ps.num_parts}, {"loops", loops}, {"face_part", face_part}, {"parts", parts}};
}

nlohmann::json seams_json(const Mesh& mesh, const std::vector<int>& seams, const std::vector<Chain>& chains) {
  std::set<std::pair<int, int>> edge_set;
  for (int e : seams) {
    const int x = mesh.vertex_input[mesh.edges[e][0]], y = mesh.vertex_input[mesh.edges[e][1]];
    edge_set.insert({std::min(x, y), std::max(x, y)});
  }
  nlohmann::json j;
  j["seam_edges"] = nlohmann::json::array();
  for (const auto& [x, y] : edge_set) j["seam_edges"].push_back({x, y});
  j["chains"] = nlohmann::json::array();
  j["loops"] = nlohmann::json::array();
  for (const Chain& c : chains) {
    nlohmann::json verts = nlohmann::json::array();
    for (int v : c.verts) verts.push_back(mesh.vertex_input[v]);
    j["chains"].push_back(verts);
    j["loops"].push_back(c.loop);
  }
  return j;
}

namespace {


// Seam edges (Mesh edge ids) from a seams JSON in input vertex ids. A welded
// or split position may have several Mesh vertices: every Mesh edge between
// copies of the two named positions is taken.
std::vector<int> read_seams(const std::string& path, const InputMesh& in, const Mesh& mesh) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorCode::kIo, path + (std::filesystem::exists(path) ? ": cannot open for reading" : ": no such file"));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kFormat, path + ": not valid JSON (" + std::string(e.what()).substr(0, 120) + ")");
  }
  std::vector<std::vector<int>> by_rep(in.positions.size());  // representative input id → mesh vertices
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const int r = mesh.vertex_input[v];
    if (r >= 0 && static_cast<size_t>(r) < by_rep.size()) by_rep[r].push_back(static_cast<int>(v));
  }
  auto copies = [&](const nlohmann::json& id) -> const std::vector<int>& {
    if (!id.is_number_integer()) throw Error(ErrorCode::kFormat, path + ": vertex ids must be integers");
    const long long v = id.get<long long>();
    if (v < 0 || static_cast<size_t>(v) >= in.positions.size())
      throw Error(ErrorCode::kInvalidArgument, path + ": vertex " + std::to_string(v) + " is not a vertex of " +
                                                   in.path + " (it has " + std::to_string(in.positions.size()) +
                                                   ")");
    const int mv = mesh.input_to_vertex[v];
    if (mv < 0)
      throw Error(ErrorCode::kInvalidArgument,
                  path + ": vertex " + std::to_string(v) + " is used by no face that survived repair");
    return by_rep[mesh.vertex_input[mv]];
  };
  std::set<int> edges;
  auto add = [&](const nlohmann::json& a, const nlohmann::json& b) {
    bool found = false;
    for (int x : copies(a))
      for (int y : copies(b)) {
        const int e = mesh.find_edge(x, y);
        if (e >= 0) {
          edges.insert(e);
          found = true;
        }
      }
    if (!found)
      throw Error(ErrorCode::kInvalidArgument, path + ": seam edge (" + a.dump() + ", " + b.dump() +
                                                   ") is not an edge of the mesh");
  };
  if (j.is_object() && j.contains("seam_edges")) {
    if (!j["seam_edges"].is_array()) throw Error(ErrorCode::kFormat, path + ": \"seam_edges\" must be an array");
    for (const auto& e : j["seam_edges"]) {
      if (!e.is_array() || e.size() != 2) throw Error(ErrorCode::kFormat, path + ": a seam edge must be [a, b]");
      add(e[0], e[1]);
    }
  } else if (j.is_object() && j.contains("chains")) {
    if (!j["chains"].is_array()) throw Error(ErrorCode::kFormat, path + ": \"chains\" must be an array");
    for (const auto& c : j["chains"]) {
      if (!c.is_array()) throw Error(ErrorCode::kFormat, path + ": a chain must be an array of vertex ids");
      for (size_t i = 0; i + 1 < c.size(); ++i) add(c[i], c[i + 1]);
    }
  } else {
    throw Error(ErrorCode::kFormat, path + ": expected {\"seam_edges\": [[a,b],...]} or {\"chains\": [[v,...],...]}");
  }
  return {edges.begin(), edges.end()};
}

// The model's decoding options of a cut (OBJ and glTF paths alike).
GenerateOptions generate_options(const CutArgs& a) {
  GenerateOptions go;
  go.seed = a.seed;
  go.temperature = a.temperature;
  go.greedy = a.greedy;
  go.threads = a.threads;
  go.max_patch_tris = a.max_patch_tris;
  return go;
}

}  // namespace

// glTF input (gltf_io.h): one atlas per glTF mesh (its triangle primitives
// together, in the world space of its first node), written back into the
// asset as TEXCOORD_<uv_set>; the output keeps everything else of the input.
CutResult cut_pipeline_gltf(const CutArgs& a) {
  if (!a.seams_out.empty() || !a.parts_out.empty() || !a.preview_out.empty() || !a.seams_from.empty())
    throw Error(ErrorCode::kInvalidArgument,
                a.input + ": --seams, --parts, --preview and --seams-from take one mesh (OBJ, PLY, OFF, STL), "
                          "not a glTF asset");
  if (!a.output.empty() && !is_gltf_path(a.output))
    throw Error(ErrorCode::kInvalidArgument, a.output + ": a glTF input is written as .gltf or .glb");
  GltfAsset asset = GltfAsset::read(a.input);
  if (asset.meshes().empty()) throw Error(ErrorCode::kInvalidMesh, a.input + ": no mesh with triangles");
  CutResult res;
  res.seam_source = a.uv_seams ? "uv" : "model";
  res.valid = true;
  nlohmann::json meshes = nlohmann::json::array();
  double distortion = 0, angle = 0;
  for (size_t i = 0; i < asset.meshes().size(); ++i) {
    const GltfMesh& gm = asset.meshes()[i];
    const std::string label = "mesh " + std::to_string(gm.mesh) + (gm.name.empty() ? "" : " \"" + gm.name + "\"");
    BuildOptions bo;
    bo.weld_tolerance = a.weld;
    RepairReport rep;
    const Mesh mesh = build_mesh(gm.soup, bo, &rep);
    std::vector<int> seams;
    if (a.uv_seams) {
      if (!mesh.has_uv) throw Error(ErrorCode::kInvalidMesh, a.input + ": --uv-seams, but " + label + " has no TEXCOORD_0");
      seams = seam_edges_from_uv(mesh, a.uv_tol);
    } else {
      seams = chain_edges(mesh, model_seams(mesh, a.weights, generate_options(a)));
    }
    AtlasOptions ao;
    ao.margin = a.margin;
    AtlasReport arep;
    const Atlas atlas = build_atlas(mesh, seams, ao, &arep);
    size_t filled = 0;
    asset.set_uvs(i, corner_uvs_from_atlas(gm.soup, mesh, atlas.tri_uv, atlas.tri_chart, &filled));
    Mesh result = mesh;
    result.tri_uv = atlas.tri_uv;
    result.tri_has_uv.assign(mesh.num_tris(), 1);
    result.has_uv = true;
    const UvMetrics metrics = compute_metrics(result);
    const int added = arep.added_disk_edges + arep.added_boundary_edges + arep.added_stretch_edges;
    meshes.push_back({{"mesh", gm.mesh},
                      {"name", gm.name},
                      {"node", gm.node},
                      {"instances", gm.instances},
                      {"triangles", mesh.num_tris()},
                      {"repairs", repair_report_json(rep)},
                      {"seam_edges", seams.size()},
                      {"charts", atlas.num_charts},
                      {"added_edges", added},
                      {"final_seam_edges", atlas.seam_edges.size()},
                      {"filled_faces", filled},
                      {"metrics", metrics_json(metrics)}});
    RepairReport& t = res.repairs;  // totals over the meshes
    t.input_vertices += rep.input_vertices;
    t.input_faces += rep.input_faces;
    t.unreferenced_vertices += rep.unreferenced_vertices;
    t.welded_vertices += rep.welded_vertices;
    t.polygons_triangulated += rep.polygons_triangulated;
    t.degenerate_faces += rep.degenerate_faces;
    t.duplicate_faces += rep.duplicate_faces;
    t.double_sided_faces += rep.double_sided_faces;
    t.flipped_faces += rep.flipped_faces;
    t.nonmanifold_edges += rep.nonmanifold_edges;
    t.split_vertices += rep.split_vertices;
    t.detached_faces += rep.detached_faces;
    t.triangles += rep.triangles;
    res.seam_edges += seams.size();
    res.final_seam_edges += atlas.seam_edges.size();
    res.charts += atlas.num_charts;
    res.added_edges += added;
    res.triangles += mesh.num_tris();
    distortion += metrics.distortion * mesh.num_tris();
    angle += metrics.angle_preservation * mesh.num_tris();
    if (!metrics.valid() && res.valid) res.validity = label + ": " + validity_summary(metrics);
    res.valid = res.valid && metrics.valid();
  }
  res.distortion = res.triangles ? distortion / res.triangles : 0;  // triangle-weighted means
  res.angle_preservation = res.triangles ? angle / res.triangles : 0;
  if (res.valid) res.validity = "valid";
  res.validity = std::to_string(asset.meshes().size()) + " meshes, " + res.validity;
  GltfWriteOptions wo;
  wo.uv_set = a.uv_set;
  wo.binary = is_glb_path(a.output);
  GltfWriteReport wrep;
  const std::string bytes = asset.write(wo, &wrep);  // also without -o: checks the UV set fits
  if (!a.output.empty()) res.outputs.push_back({a.output, bytes});
  if (!a.report_out.empty()) {
    nlohmann::json j = {{"input", a.input},
                        {"output", a.output},
                        {"seams_from", res.seam_source},
                        {"repairs", repair_report_json(res.repairs)},
                        {"meshes", meshes},
                        {"gltf", {{"uv_set", a.uv_set},
                                  {"primitives_rewritten", wrep.primitives_rewritten},
                                  {"vertices_in", wrep.vertices_in},
                                  {"vertices_out", wrep.vertices_out},
                                  {"split_vertices", wrep.split_vertices},
                                  {"bytes", wrep.bytes}}}};
    res.outputs.push_back({a.report_out, j.dump(2) + "\n"});
  }
  return res;
}

CutResult cut_pipeline(const CutArgs& a) {
  if (is_gltf_path(a.input)) return cut_pipeline_gltf(a);
  if (is_gltf_path(a.output))
    throw Error(ErrorCode::kInvalidArgument, a.output + ": glTF output needs a glTF input (.gltf or .glb)");
  // OpenMesh's readers keep their state in process-wide objects: one load at
  // a time when batch runs files in parallel.
  static std::mutex load_mutex;
  const InputMesh in = [&] {
    std::lock_guard<std::mutex> lock(load_mutex);
    return load_mesh(a.input);
  }();
  BuildOptions bo;
  bo.weld_tolerance = a.weld;
  RepairReport rep;
  const Mesh mesh = build_mesh(in, bo, &rep);

  std::vector<int> seams;
  std::string seam_source;
  nlohmann::json model_j;
  if (!a.seams_from.empty()) {
    seams = read_seams(a.seams_from, in, mesh);
    seam_source = a.seams_from;
  } else if (a.uv_seams) {
    if (!mesh.has_uv) throw Error(ErrorCode::kInvalidMesh, a.input + ": --uv-seams, but the mesh has no UVs");
    seams = seam_edges_from_uv(mesh, a.uv_tol);
    seam_source = "uv";
  } else {
    seams = chain_edges(mesh, model_seams(mesh, a.weights, generate_options(a)));
    seam_source = "model";
    model_j = {{"weights", a.weights.empty() ? std::string("embedded: ") + default_model_source() : a.weights},
               {"seed", a.seed},
               {"temperature", a.greedy ? 0.0 : a.temperature},
               {"greedy", a.greedy}};
  }
  const std::vector<Chain> input_chains = chaining_seams(mesh, seams);

  AtlasOptions ao;
  ao.margin = a.margin;
  AtlasReport arep;
  const Atlas atlas = build_atlas(mesh, seams, ao, &arep);

  Mesh result = mesh;
  result.tri_uv = atlas.tri_uv;
  result.tri_has_uv.assign(mesh.num_tris(), 1);
  result.has_uv = true;
  const UvMetrics metrics = compute_metrics(result);
  ObjWriteReport wrep;
  const std::string obj = obj_with_uvs(in, mesh, atlas.tri_uv, atlas.tri_chart, &wrep);
  const std::vector<Chain> final_chains = chaining_seams(mesh, atlas.seam_edges);

  // Everything is computed before anything is written.
  CutResult res;
  std::vector<std::pair<std::string, std::string>>& outputs = res.outputs;
  if (!a.output.empty()) outputs.push_back({a.output, obj});
  if (!a.seams_out.empty()) {
    nlohmann::json j = seams_json(mesh, atlas.seam_edges, final_chains);
    j["mesh"] = {{"file", a.input}, {"vertices", mesh.num_vertices()}, {"triangles", mesh.num_tris()},
                 {"edges", mesh.edges.size()}, {"repairs", repair_report_json(rep)}};
    j["seams_from"] = seam_source;
    if (!model_j.is_null()) j["model"] = model_j;
    outputs.push_back({a.seams_out, j.dump() + "\n"});
  }
  if (!a.parts_out.empty()) {
    nlohmann::json j = parts_json(in, mesh, input_chains);
    j["chains"] = seams_json(mesh, seams, input_chains)["chains"];
    outputs.push_back({a.parts_out, j.dump() + "\n"});
  }
  if (!a.report_out.empty()) {
    nlohmann::json atlas_j = {{"charts", arep.charts},
                              {"input_seam_edges", arep.input_seam_edges},
                              {"added_disk_edges", arep.added_disk_edges},
                              {"added_boundary_edges", arep.added_boundary_edges},
                              {"added_stretch_edges", arep.added_stretch_edges},
                              {"split_charts", arep.split_charts},
                              {"tutte_fallbacks", arep.tutte_fallbacks},
                              {"notes", arep.notes},
                              {"max_area_stretch", arep.max_area_stretch},
                              {"mean_area_stretch", arep.mean_area_stretch},
                              {"utilisation", arep.utilisation},
                              {"final_seam_edges", atlas.seam_edges.size()},
                              {"margin", a.margin}};
    nlohmann::json j = {{"input", a.input},
                        {"output", a.output},
                        {"seams_from", seam_source},
                        {"model", model_j},
                        {"repairs", repair_report_json(rep)},
                        {"atlas", atlas_j},
                        {"obj", {{"faces_written", wrep.faces_written},
                                 {"uvs", wrep.uvs},
                                 {"split_polygons", wrep.split_polygons},
                                 {"filled_faces", wrep.filled_faces},
                                 {"copied_source_lines", wrep.copied_source}}},
                        {"metrics", metrics_json(metrics)}};
    outputs.push_back({a.report_out, j.dump(2) + "\n"});
  }
  if (!a.preview_out.empty()) {
    PreviewOptions po;
    po.title = std::filesystem::path(a.input).filename().string();
    outputs.push_back({a.preview_out, render_preview_png(mesh, atlas.tri_uv, atlas.tri_chart, final_chains, po)});
  }
  res.repairs = rep;
  res.seam_source = seam_source;
  res.seam_edges = seams.size();
  res.final_seam_edges = atlas.seam_edges.size();
  res.charts = atlas.num_charts;
  res.added_edges = arep.added_disk_edges + arep.added_boundary_edges + arep.added_stretch_edges;
  res.triangles = mesh.num_tris();
  res.distortion = metrics.distortion;
  res.angle_preservation = metrics.angle_preservation;
  res.valid = metrics.valid();
  res.validity = validity_summary(metrics);
  return res;
}

void write_cut_outputs(const CutResult& r) {
  for (const auto& [path, text] : r.outputs) {  // a missing folder fails before anything is written
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (path != "-" && !dir.empty() && !std::filesystem::is_directory(dir, ec))
      throw Error(ErrorCode::kIo, path + ": folder " + dir.string() + " does not exist");
  }
  for (const auto& [path, text] : r.outputs) write_output(path, text);
}

namespace {

void run_cut(const CutArgs& a) {
  const CutResult r = cut_pipeline(a);
  write_cut_outputs(r);
  if (!a.quiet) {
    std::cerr << "seamgen: " << a.input << ": " << r.repairs.summary() << "\n";
    std::cerr << "seamgen: " << r.seam_edges << " seam edges (" << r.seam_source << ") -> " << r.charts
              << " charts, " << r.added_edges << " edges added; distortion " << r.distortion
              << ", angle preservation " << r.angle_preservation << "; " << r.validity << " -> "
              << r.outputs.front().first << "\n";
  }
}

}  // namespace

void register_cut(CLI::App& root, Action& run) {
  auto args = std::make_shared<CutArgs>();
  CLI::App* cmd = root.add_subcommand(
      "cut", "Cut seams and build a UV atlas: writes the mesh with UVs (OBJ), optionally seams, report, parts and "
             "a preview PNG");
  cmd->add_option("input", args->input, "Mesh (.obj, .ply, .off, .stl) or glTF asset (.gltf, .glb)")->required();
  cmd->add_option("-o,--output", args->output, "Output OBJ with UVs (.gltf / .glb for a glTF input)");
  cmd->add_option("--uv-set", args->uv_set,
                  "glTF: the TEXCOORD set the UVs go to (0 replaces TEXCOORD_0; 1 keeps it and adds TEXCOORD_1, "
                  "for lightmaps)")
      ->capture_default_str()
      ->check(CLI::Range(0, 31));
  cmd->add_option("--seams", args->seams_out, "Write the final seams (input + added) as seams JSON");
  cmd->add_option("--report", args->report_out, "Write a JSON report: repairs, atlas, metrics of the result");
  cmd->add_option("--preview", args->preview_out, "Write a preview PNG (four views with seams, UV layout)");
  cmd->add_option("--parts", args->parts_out, "Write the loop-induced part segmentation (part id per input face)");
  cmd->add_option("--seams-from", args->seams_from,
                  "Use these seams (JSON of `seamgen seams`: seam_edges or chains, input vertex ids) instead of "
                  "the model's");
  cmd->add_flag("--uv-seams", args->uv_seams, "Use the mesh's own UV seams instead of the model's");
  cmd->add_option("--weights", args->weights, "Model weights file (default: the model embedded in seamgen)");
  cmd->add_option("--seed", args->seed, "Sampling seed (part c uses a seed derived from it)")->capture_default_str();
  cmd->add_option("--temperature", args->temperature, "Sampling temperature")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 10.0));
  cmd->add_flag("--greedy", args->greedy, "Greedy decoding (no sampling)");
  cmd->add_option("--threads", args->threads, "Parts decoded in parallel (0 = all cores)")->capture_default_str();
  cmd->add_option("--max-patch-tris", args->max_patch_tris,
                  "Parts with more triangles are decoded in patches of at most this many (0 = whole parts)")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  cmd->add_option("--margin", args->margin, "Gap between charts in the [0,1] square")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.2));
  cmd->add_option("--weld-tolerance", args->weld,
                  "Merge vertices closer than this fraction of the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--uv-tolerance", args->uv_tol, "UVs closer than this (relative to the UV extent) are equal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->callback([args, &run] {
    if (args->output.empty() && args->seams_out.empty() && args->report_out.empty() && args->preview_out.empty() &&
        args->parts_out.empty())
      throw CLI::ValidationError("cut", "give at least one output: -o OUT.obj, --seams, --report, --preview or --parts");
    if (!args->seams_from.empty() && args->uv_seams)
      throw CLI::ValidationError("cut", "--seams-from and --uv-seams exclude each other");
    run = [args] { run_cut(*args); };
  });
}

}  // namespace seamgen::cli
