// The public file API (seamgen/seamgen_io.h) over the engine: mesh files and
// glTF assets through the cut pipeline of api.cc (detail::cut_mesh), and the
// files the `seamgen` command writes (OBJ, seams / parts / report JSON,
// preview PNG, metrics text) as bytes.
#include "seamgen/seamgen_io.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "api/api_internal.h"
#include "base/error.h"
#include "io/gltf_io.h"
#include "io/obj_writer.h"
#include "io/preview.h"
#include "seams/seams.h"
#include "seamgen/weights.h"

namespace seamgen::api {

namespace {

using detail::fail;
using detail::Failure;
using nlohmann::json;

// Every exception becomes an Error whose message is the exception's own
// (the file API's messages are the CLI's words).
template <class F>
Error guarded_io(F&& f) {
  return detail::guarded(std::forward<F>(f), detail::ErrorWords::kAsThrown);
}

// ─── JSON pieces ───────────────────────────────────────────────────────────

json repair_report_json(const RepairReport& r) {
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

json metrics_json(const UvMetrics& m, bool per_chart = false) {
  json j = {
      {"triangles", m.triangles},
      {"charts", m.charts},
      {"distortion", m.distortion},
      {"angle_preservation", m.angle_preservation},
      {"compactness", m.compactness},
      {"convexity", m.convexity},
      {"comb_charts", m.comb_charts},
      {"comb_share", m.comb_share},
      {"seam_edges", m.seam_edges},
      {"seam_length", m.seam_length},
      {"surface_area", m.surface_area},
      {"seam_length_per_area", m.seam_length_per_area},
      {"seam_length_per_sqrt_area", m.seam_length_per_sqrt_area},
      {"boundary_loops", m.boundary_loops},
      {"jaggedness", m.jaggedness},
      {"boundary_turning", m.boundary_turning},
      {"uv_area", m.uv_area},
      {"utilisation", m.utilisation},
      {"utilisation_bbox", m.utilisation_bbox},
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
    json charts = json::array();
    for (const ChartMetrics& c : m.per_chart)
      charts.push_back({{"triangles", c.triangles},
                        {"uv_area", c.uv_area},
                        {"area_3d", c.area_3d},
                        {"perimeter", c.perimeter},
                        {"compactness", c.compactness},
                        {"convexity", c.convexity},
                        {"rectangularity", c.rectangularity},
                        {"comb", c.comb},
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
  row("comb or sliver charts", cnt(m.comb_charts), "4*pi*A/P^2 < 0.1 and no straight strip (A / box < 0.8)");
  row("seam edges", cnt(m.seam_edges), "");
  row("seam length / area", num(m.seam_length_per_area), "L/A, mesh scaled to the [-1,1] box");
  row("seam length / sqrt(area)", num(m.seam_length_per_sqrt_area), "L/sqrt(A), scale-free");
  row("boundary loops", cnt(m.boundary_loops), "");
  row("jaggedness", num(m.jaggedness), "mean turning per sample, 64 per loop (lower is smoother)");
  row("boundary turning", num(m.boundary_turning), "per loop, sum|turn| / 2pi (1 = convex)");
  row("utilisation", num(m.utilisation), "UV area / area of the [0,1] square (higher is tighter)");
  row("utilisation (UV box)", num(m.utilisation_bbox), "UV area / area of the UVs' bounding box");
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

// The seams JSON: seam_edges, chains and loops in the input's vertex ids (a
// welded vertex named by its lowest id).
json seams_json(const Mesh& mesh, const std::vector<int>& seams, const std::vector<Chain>& chains) {
  std::set<std::pair<int, int>> edge_set;
  for (int e : seams) {
    const int x = mesh.vertex_input[mesh.edges[e][0]], y = mesh.vertex_input[mesh.edges[e][1]];
    edge_set.insert({std::min(x, y), std::max(x, y)});
  }
  json j;
  j["seam_edges"] = json::array();
  for (const auto& [x, y] : edge_set) j["seam_edges"].push_back({x, y});
  j["chains"] = json::array();
  j["loops"] = json::array();
  for (const Chain& c : chains) {
    json verts = json::array();
    for (int v : c.verts) verts.push_back(mesh.vertex_input[v]);
    j["chains"].push_back(verts);
    j["loops"].push_back(c.loop);
  }
  return j;
}

// The loop-induced part segmentation (loop_parts): a part id per input face,
// numbered coarse to fine; chains are indices into `chains`.
json parts_json(const InputMesh& in, const Mesh& mesh, const std::vector<Chain>& chains) {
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
  json parts = json::array();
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

void add_repairs(RepairReport& t, const RepairReport& r) {
  t.input_vertices += r.input_vertices;
  t.input_faces += r.input_faces;
  t.unreferenced_vertices += r.unreferenced_vertices;
  t.welded_vertices += r.welded_vertices;
  t.polygons_triangulated += r.polygons_triangulated;
  t.degenerate_faces += r.degenerate_faces;
  t.duplicate_faces += r.duplicate_faces;
  t.double_sided_faces += r.double_sided_faces;
  t.flipped_faces += r.flipped_faces;
  t.nonmanifold_edges += r.nonmanifold_edges;
  t.split_vertices += r.split_vertices;
  t.detached_faces += r.detached_faces;
  t.triangles += r.triangles;
}

// ─── mesh files ────────────────────────────────────────────────────────────

MeshFile to_mesh_file(const InputMesh& in) {
  MeshFile f;
  f.path = in.path;
  f.positions.reserve(3 * in.positions.size());
  for (const Vec3& p : in.positions) f.positions.insert(f.positions.end(), p.begin(), p.end());
  f.face_offsets = in.face_offsets;
  f.corner_vertex = in.corner_vertex;
  f.corner_uvs.resize(2 * in.corner_uv.size());
  for (size_t c = 0; c < in.corner_uv.size(); ++c) {
    f.corner_uvs[2 * c] = in.corner_uv[c][0];
    f.corner_uvs[2 * c + 1] = in.corner_uv[c][1];
  }
  f.corner_has_uv = in.corner_has_uv;
  f.has_uvs = in.has_uv;
  f.reader_skipped_faces = in.reader_skipped_faces;
  for (size_t face = 0; face < in.num_faces(); ++face) {
    const uint32_t b = in.face_offsets[face], e = in.face_offsets[face + 1];
    for (uint32_t c = b + 1; c + 1 < e; ++c)
      for (uint32_t k : {b, c, c + 1}) {
        f.triangles.push_back(in.corner_vertex[k]);
        if (f.has_uvs) {
          const bool has = k < in.corner_has_uv.size() && in.corner_has_uv[k];
          f.triangle_uvs.push_back(has ? in.corner_uv[k][0] : 0.0);
          f.triangle_uvs.push_back(has ? in.corner_uv[k][1] : 0.0);
        }
      }
  }
  return f;
}

InputMesh to_input_mesh(const MeshFile& f) {
  const size_t corners = f.corner_vertex.size();
  if (f.positions.size() % 3 != 0) fail(Status::kInvalidArgument, "positions: not 3 numbers per vertex");
  if (f.face_offsets.empty() ? corners != 0 : (f.face_offsets.front() != 0 || f.face_offsets.back() != corners))
    fail(Status::kInvalidArgument, "face_offsets do not span corner_vertex");
  if (f.corner_uvs.size() != 2 * corners || f.corner_has_uv.size() != corners) {
    if (f.has_uvs) fail(Status::kInvalidArgument, "corner_uvs / corner_has_uv: not one UV per corner");
  }
  InputMesh in;
  in.path = f.path;
  in.positions.resize(f.vertex_count());
  for (size_t v = 0; v < in.positions.size(); ++v)
    in.positions[v] = {f.positions[3 * v], f.positions[3 * v + 1], f.positions[3 * v + 2]};
  in.face_offsets = f.face_offsets;
  in.corner_vertex = f.corner_vertex;
  in.corner_uv.assign(corners, Vec2{0, 0});
  in.corner_has_uv.assign(corners, 0);
  if (f.corner_uvs.size() == 2 * corners && f.corner_has_uv.size() == corners) {
    for (size_t c = 0; c < corners; ++c) in.corner_uv[c] = {f.corner_uvs[2 * c], f.corner_uvs[2 * c + 1]};
    in.corner_has_uv = f.corner_has_uv;
  }
  in.has_uv = f.has_uvs;
  in.reader_skipped_faces = f.reader_skipped_faces;
  return in;
}

json model_json(const Engine::Impl& engine, const CutOptions& o) {
  json j = {{"weights", engine.source},
            {"seed", o.seed},
            {"temperature", o.greedy ? 0.0 : o.temperature},
            {"greedy", o.greedy}};
  j["encoder"] = engine.model->encoder_math() == EncoderMath::kBF16 ? "bf16" : "f32";
  return j;
}

// The preview's up axis by the file's format: +z for STL (3D printing and
// CAD), +y for glTF (its spec) and the others.
int default_up_axis(const std::string& path) { return ::seamgen::lower_ext(path) == ".stl" ? 2 : 1; }

std::string seam_source_name(const CutOptions& o, const std::string& seams_name) {
  switch (o.seams) {
    case SeamSource::kModel: return "model";
    case SeamSource::kInputUvs: return "uv";
    case SeamSource::kEdges: return seams_name.empty() ? "edges" : seams_name;
  }
  return "model";
}

}  // namespace

bool is_gltf_path(const std::string& path) { return ::seamgen::is_gltf_path(path); }
bool is_glb_path(const std::string& path) { return ::seamgen::is_glb_path(path); }

MeshInput MeshFile::input() const {
  MeshInput m;
  m.positions = positions.data();
  m.position_type = RealType::kFloat64;
  m.vertex_count = vertex_count();
  m.indices = triangles.data();
  m.index_type = IndexType::kInt64;
  m.triangle_count = triangles.size() / 3;
  if (has_uvs && triangle_uvs.size() == 2 * triangles.size()) {
    m.uvs = triangle_uvs.data();
    m.uv_type = RealType::kFloat64;
    m.uv_layout = UvLayout::kPerCorner;
  }
  return m;
}

Error load_mesh_file(const std::string& path, MeshFile* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  MeshFile f;
  Error e = guarded_io([&] {
    f = to_mesh_file(load_mesh(path));
  });
  if (e) return e;
  *out = std::move(f);
  return {};
}

// ─── FileCut ───────────────────────────────────────────────────────────────

// The relative path from folder `from` to `to` ('/'-separated), "" when
// they are the same folder, or `to` itself when no relative path exists.
static std::string relative_folder(const std::filesystem::path& to, const std::filesystem::path& from) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A bare file name's folder is the working directory ("" is no path).
  const fs::path f = fs::weakly_canonical(fs::absolute(from.empty() ? fs::path(".") : from, ec), ec);
  if (ec) return "";
  const fs::path t = fs::weakly_canonical(fs::absolute(to.empty() ? fs::path(".") : to, ec), ec);
  if (ec || f == t) return "";
  fs::path rel = t.lexically_relative(f);
  if (rel.empty()) rel = t;
  const std::string r = rel.generic_string();
  return r == "." ? "" : r;
}

// An OBJ written into `output_dir` instead of next to `input`: each
// `mtllib` name that is a relative path is rewritten to resolve from the new
// folder (the .mtl's own texture paths are relative to the .mtl, so they
// still resolve). Other lines are left as they are.
static std::string rebase_mtllib(const std::string& text, const std::string& input, const std::string& output_dir) {
  if (output_dir.empty()) return text;
  const std::string rel = relative_folder(std::filesystem::path(input).parent_path(), output_dir);
  if (rel.empty()) return text;
  std::string out;
  out.reserve(text.size() + 64);
  size_t i = 0;
  while (i < text.size()) {
    size_t j = text.find('\n', i);
    if (j == std::string::npos) j = text.size();
    const std::string line = text.substr(i, j - i);
    if (line.rfind("mtllib ", 0) == 0 || line.rfind("mtllib\t", 0) == 0) {
      // names after the keyword; a name with spaces is one name when that file exists
      std::string names = line.substr(7);
      while (!names.empty() && (names.back() == '\r' || names.back() == ' ')) names.pop_back();
      const std::filesystem::path dir = std::filesystem::path(input).parent_path();
      std::vector<std::string> parts;
      std::error_code ec;
      if (std::filesystem::exists(dir / names, ec)) {
        parts.push_back(names);
      } else {
        std::istringstream ss(names);
        for (std::string n; ss >> n;) parts.push_back(n);
      }
      std::string rewritten = "mtllib";
      for (const std::string& n : parts) {
        const bool absolute = !n.empty() && (n[0] == '/' || n[0] == '\\');
        rewritten += " " + (absolute ? n : rel + "/" + n);
      }
      out += rewritten;
    } else {
      out += line;
    }
    if (j < text.size()) out += '\n';
    i = j + 1;
  }
  return out;
}

// The prefix that makes an image URI relative to the asset at `input`
// resolve from `output_dir` ("" when it is the asset's own folder).
static std::string image_uri_prefix(const std::string& input, const std::string& output_dir) {
  if (output_dir.empty()) return "";
  const std::string rel = relative_folder(std::filesystem::path(input).parent_path(), output_dir);
  if (rel.empty()) return "";
  std::string out;
  for (char ch : rel) {
    if (ch == ' ') out += "%20";
    else if (ch == '%') out += "%25";
    else out += ch;
  }
  return out + "/";
}

struct FileCut::Impl {
  InputMesh in;
  detail::Cut cut;
  FileCutSummary summary;
  json model;      // null unless the seams came from the model
  double margin = 0;
  std::string output_dir;  // FileCutOptions::output_dir
  int preview_up_axis = 1;  // FileCutOptions::preview_up_axis

  // The OBJ text and its write report, made once (obj() and report_json()).
  const std::string& obj(ObjWriteReport* report) const {
    std::call_once(obj_once, [&] {
      obj_text = rebase_mtllib(obj_with_uvs(in, cut.mesh, cut.atlas.tri_uv, cut.atlas.tri_chart, &obj_report),
                               in.path, output_dir);
    });
    if (report) *report = obj_report;
    return obj_text;
  }
  mutable std::once_flag obj_once;
  mutable std::string obj_text;
  mutable ObjWriteReport obj_report;
};

FileCut::FileCut(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FileCut::~FileCut() = default;

Error FileCut::run(const Engine* engine, const MeshFile& file, const FileCutOptions& options,
                   std::unique_ptr<FileCut>* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  auto impl = std::make_unique<Impl>();
  Error e = guarded_io([&] {
    CutOptions o = options.cut;
    o.reuse_valid_uvs = false;
    detail::check_options(o);
    if (o.seams == SeamSource::kModel && !engine)
      fail(Status::kInvalidArgument, "seams from the model, but no engine was given");
    impl->in = to_input_mesh(file);
    detail::Names names;
    names.input = file.path;
    names.no_uvs = file.path + ": --uv-seams, but the mesh has no UVs";
    names.edges = options.seams_name.empty() ? std::string("edges") : options.seams_name;
    names.keep = options.keep_name;
    names.forbid = options.forbid_name;
    detail::Reporter rep(o);
    rep.progress(Stage::kPrepare, 0);
    const Model* model = engine ? engine->impl_->model.get() : nullptr;
    detail::cut_mesh(model, impl->in, o, rep, names, impl->cut);
    const detail::Cut& c = impl->cut;
    FileCutSummary& s = impl->summary;
    s.repairs = c.repairs.summary();
    s.seams_from = seam_source_name(o, options.seams_name);
    s.source_seam_edges = c.source_seams.size();
    s.seam_edges = c.atlas.seam_edges.size();
    s.charts = c.atlas.num_charts;
    s.added_edges = c.added_edges;
    s.kept_edges = c.keep_edges.size();
    s.forbidden_edges = c.forbid_edges.size();
    s.forced_edges = c.atlas_report.forced_edges.size();
    s.triangles = c.mesh.num_tris();
    s.distortion = c.metrics.distortion;
    s.angle_preservation = c.metrics.angle_preservation;
    s.valid = c.metrics.valid();
    s.validity = validity_summary(c.metrics);
    if (o.seams == SeamSource::kModel) impl->model = model_json(*engine->impl_, o);
    impl->margin = o.margin;
    impl->output_dir = options.output_dir;
    if (options.preview_up_axis < -1 || options.preview_up_axis > 2)
      fail(Status::kInvalidArgument, "preview_up_axis must be -1 (by the file's format), 0, 1 or 2");
    impl->preview_up_axis = options.preview_up_axis < 0 ? default_up_axis(file.path) : options.preview_up_axis;
    rep.progress(Stage::kDone, 100);
  });
  if (e) return e;
  out->reset(new FileCut(std::move(impl)));
  return {};
}

const FileCutSummary& FileCut::summary() const { return impl_->summary; }

Error FileCut::obj(std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    *out = impl_->obj(nullptr);
  });
}

Error FileCut::seams_json(std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    const detail::Cut& c = impl_->cut;
    json j = ::seamgen::api::seams_json(c.mesh, c.atlas.seam_edges, chaining_seams(c.mesh, c.atlas.seam_edges));
    j["mesh"] = {{"file", impl_->in.path},         {"vertices", c.mesh.num_vertices()},
                 {"triangles", c.mesh.num_tris()}, {"edges", c.mesh.edges.size()},
                 {"repairs", repair_report_json(c.repairs)}};
    j["seams_from"] = impl_->summary.seams_from;
    if (!impl_->model.is_null()) j["model"] = impl_->model;
    *out = j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  });
}

Error FileCut::parts_json(std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    const detail::Cut& c = impl_->cut;
    const std::vector<Chain> chains = chaining_seams(c.mesh, c.source_seams);
    json j = ::seamgen::api::parts_json(impl_->in, c.mesh, chains);
    j["chains"] = ::seamgen::api::seams_json(c.mesh, c.source_seams, chains)["chains"];
    *out = j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  });
}

// The user's seam constraints in a report: kept and forbidden edge counts,
// the forbidden edges the atlas still cut (input vertex id pairs) and the
// charts left whole over the stretch bound to spare forbidden edges.
json constraints_json(const detail::Cut& c) {
  json forced = json::array();
  std::set<std::pair<int, int>> pairs;
  for (int e : c.atlas_report.forced_edges) {
    const int a = c.mesh.vertex_input[c.mesh.edges[e][0]], b = c.mesh.vertex_input[c.mesh.edges[e][1]];
    pairs.insert({std::min(a, b), std::max(a, b)});
  }
  for (const auto& [a, b] : pairs) forced.push_back({a, b});
  return {{"kept_edges", c.keep_edges.size()},
          {"forbidden_edges", c.forbid_edges.size()},
          {"forced_edges", forced},
          {"stretched_for_forbidden", c.atlas_report.stretched_for_forbidden}};
}

// Best of K (CutOptions::candidates > 1): every candidate's scores, by part.
json candidates_json(const detail::Cut& c) {
  json parts = json::array();
  for (size_t i = 0; i < c.candidates.size();) {
    const int comp = c.candidates[i].component;
    json list = json::array();
    int chosen = 0;
    for (; i < c.candidates.size() && c.candidates[i].component == comp; ++i) {
      const CandidateScore& s = c.candidates[i];
      if (s.chosen) chosen = s.candidate;
      list.push_back({{"candidate", s.candidate},
                      {"seed", s.seed},
                      {"seam_edges", s.seam_edges},
                      {"charts", s.charts},
                      {"distortion", s.distortion},
                      {"angle_distortion", s.angle_distortion},
                      {"seam_length_per_sqrt_area", s.seam_length_per_sqrt_area},
                      {"compactness", s.compactness},
                      {"jaggedness", s.jaggedness},
                      {"rank_sum", s.rank_sum}});
    }
    parts.push_back({{"component", comp}, {"chosen", chosen}, {"candidates", list}});
  }
  return parts;
}

Error FileCut::report_json(const std::string& output_path, std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    const detail::Cut& c = impl_->cut;
    const AtlasReport& arep = c.atlas_report;
    ObjWriteReport wrep;
    impl_->obj(&wrep);
    json atlas_j = {{"charts", arep.charts},
                    {"input_seam_edges", arep.input_seam_edges},
                    {"added_disk_edges", arep.added_disk_edges},
                    {"added_boundary_edges", arep.added_boundary_edges},
                    {"added_stretch_edges", arep.added_stretch_edges},
                    {"split_charts", arep.split_charts},
                    {"pack_split_charts", arep.pack_split_charts},
                    {"added_pack_edges", arep.added_pack_edges},
                    {"merged_slivers", arep.merged_slivers},
                    {"merged_tiny", arep.merged_tiny},
                    {"straightened_strips", arep.straightened_strips},
                    {"uv_scale", arep.uv_scale},
                    {"max_uv_scale", arep.max_uv_scale},
                    {"removed_seam_edges", arep.removed_seam_edges},
                    {"tutte_fallbacks", arep.tutte_fallbacks},
                    {"notes", arep.notes},
                    {"max_area_stretch", arep.max_area_stretch},
                    {"mean_area_stretch", arep.mean_area_stretch},
                    {"utilisation", arep.utilisation},
                    {"final_seam_edges", c.atlas.seam_edges.size()},
                    {"margin", impl_->margin},
                    {"margin_used", arep.margin_used}};
    json j = {{"input", impl_->in.path},
              {"output", output_path},
              {"seams_from", impl_->summary.seams_from},
              {"model", impl_->model},
              {"repairs", repair_report_json(c.repairs)},
              {"atlas", atlas_j},
              {"constraints", constraints_json(c)},
              {"candidates", candidates_json(c)},
              {"obj", {{"faces_written", wrep.faces_written},
                       {"uvs", wrep.uvs},
                       {"split_polygons", wrep.split_polygons},
                       {"filled_faces", wrep.filled_faces},
                       {"copied_source_lines", wrep.copied_source}}},
              {"metrics", metrics_json(c.metrics)}};
    *out = j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  });
}

Error FileCut::preview_png(std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    const detail::Cut& c = impl_->cut;
    PreviewOptions po;
    po.title = std::filesystem::path(impl_->in.path).filename().string();
    po.up_axis = impl_->preview_up_axis;
    *out = render_preview_png(c.mesh, c.atlas.tri_uv, c.atlas.tri_chart, chaining_seams(c.mesh, c.atlas.seam_edges),
                              po);
  });
}

// ─── GltfCut ───────────────────────────────────────────────────────────────

// The glTF meshes that get one atlas together: with `shared`, meshes whose
// triangle primitives share a material, transitively (union-find over the
// materials), each group in the order of its first mesh; else one per mesh.
std::vector<std::vector<size_t>> atlas_groups(const std::vector<GltfMesh>& meshes, bool shared) {
  const size_t n = meshes.size();
  std::vector<size_t> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  if (shared) {
    std::map<int, size_t> first_user;  // material -> first mesh using it
    for (size_t i = 0; i < n; ++i) {
      std::vector<uint8_t> used(meshes[i].primitive_material.size(), 0);
      for (int p : meshes[i].face_primitive) used[p] = 1;
      for (size_t p = 0; p < used.size(); ++p) {
        const int mat = meshes[i].primitive_material[p];
        if (!used[p] || mat < 0) continue;
        const auto [it, fresh] = first_user.emplace(mat, i);
        if (!fresh) {
          const size_t a = find(it->second), b = find(i);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
      }
    }
  }
  std::vector<std::vector<size_t>> groups;
  std::map<size_t, size_t> group_of_root;
  for (size_t i = 0; i < n; ++i) {
    const auto [it, fresh] = group_of_root.emplace(find(i), groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  return groups;
}

struct GltfCut::Impl {
  std::string input;
  std::string bytes;
  FileCutSummary summary;
  RepairReport repairs;  // totals
  json meshes = json::array();
  int uv_set = 0;
  GltfWriteReport write_report;
};

GltfCut::GltfCut(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfCut::~GltfCut() = default;

Error GltfCut::run(const Engine* engine, const std::string& path, const GltfCutOptions& options,
                   std::unique_ptr<GltfCut>* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  auto impl = std::make_unique<Impl>();
  Error e = guarded_io([&] {
    CutOptions o = options.cut;
    o.reuse_valid_uvs = false;
    detail::check_options(o);
    if (o.seams == SeamSource::kEdges)
      fail(Status::kInvalidArgument,
           path + ": seam edges name the vertices of one mesh; a glTF asset takes its seams from the model or its UVs");
    if (!o.keep_seams.empty() || !o.forbid_seams.empty())
      fail(Status::kInvalidArgument, path + ": kept and forbidden seams name the vertices of one mesh; for a glTF "
                                            "asset use the sharp-edge or UV-seam constraints");
    if (o.seams == SeamSource::kModel && !engine)
      fail(Status::kInvalidArgument, "seams from the model, but no engine was given");
    GltfAsset asset = GltfAsset::read(path);
    if (asset.meshes().empty()) fail(Status::kInvalidMesh, path + ": no mesh with triangles");
    const Model* model = engine ? engine->impl_->model.get() : nullptr;
    detail::Reporter rep(o);
    rep.progress(Stage::kPrepare, 0);
    FileCutSummary& res = impl->summary;
    impl->input = path;
    impl->uv_set = options.uv_set;
    res.seams_from = seam_source_name(o, "");
    res.valid = true;
    double distortion = 0, angle = 0;
    const std::vector<std::vector<size_t>> groups = atlas_groups(asset.meshes(), options.shared_atlas);
    for (const std::vector<size_t>& group : groups) {
      const GltfMesh& gm = asset.meshes()[group[0]];
      std::string label;
      json ids = json::array(), mesh_names = json::array();
      for (size_t i : group) {
        const GltfMesh& g = asset.meshes()[i];
        label += (label.empty() ? "mesh " : ", mesh ") + std::to_string(g.mesh) +
                 (g.name.empty() ? "" : " \"" + g.name + "\"");
        ids.push_back(g.mesh);
        mesh_names.push_back(g.name);
      }
      detail::Names names;
      names.input = path;
      names.no_uvs = path + ": --uv-seams, but " + label + (group.size() > 1 ? " have" : " has") + " no TEXCOORD_0";
      // The group's meshes as one soup (each keeps its own vertices and faces).
      std::vector<size_t> corner_begin;
      InputMesh joined;
      const InputMesh* soup = &gm.soup;
      if (group.size() > 1) {
        joined.path = gm.soup.path;
        for (size_t i : group) {
          const InputMesh& s = asset.meshes()[i].soup;
          const int64_t base = static_cast<int64_t>(joined.positions.size());
          corner_begin.push_back(joined.corner_vertex.size());
          joined.positions.insert(joined.positions.end(), s.positions.begin(), s.positions.end());
          for (size_t f = 0; f < s.num_faces(); ++f) {
            std::vector<int64_t> verts;
            std::vector<Vec2> uvs;
            bool all_uv = true;
            for (uint32_t k = s.face_offsets[f]; k < s.face_offsets[f + 1]; ++k) {
              verts.push_back(s.corner_vertex[k] + base);
              all_uv = all_uv && k < s.corner_has_uv.size() && s.corner_has_uv[k];
              if (k < s.corner_uv.size()) uvs.push_back(s.corner_uv[k]);
            }
            joined.add_face(verts, all_uv ? uvs : std::vector<Vec2>{});
          }
          joined.reader_skipped_faces += s.reader_skipped_faces;
        }
        corner_begin.push_back(joined.corner_vertex.size());
        soup = &joined;
      }
      detail::Cut c;
      detail::cut_mesh(model, *soup, o, rep, names, c);
      size_t filled = 0;
      std::vector<Vec2> uvs = corner_uvs_from_atlas(*soup, c.mesh, c.atlas.tri_uv, c.atlas.tri_chart, &filled);
      if (group.size() == 1) {
        asset.set_uvs(group[0], std::move(uvs));
      } else {
        for (size_t g = 0; g < group.size(); ++g)
          asset.set_uvs(group[g], std::vector<Vec2>(uvs.begin() + corner_begin[g], uvs.begin() + corner_begin[g + 1]));
      }
      const UvMetrics& metrics = c.metrics;
      impl->meshes.push_back({{"mesh", gm.mesh},
                              {"name", gm.name},
                              {"node", gm.node},
                              {"instances", gm.instances},
                              {"meshes", ids},
                              {"names", mesh_names},
                              {"triangles", c.mesh.num_tris()},
                              {"repairs", repair_report_json(c.repairs)},
                              {"seam_edges", c.source_seams.size()},
                              {"charts", c.atlas.num_charts},
                              {"added_edges", c.added_edges},
                              {"final_seam_edges", c.atlas.seam_edges.size()},
                              {"constraints", constraints_json(c)},
                              {"candidates", candidates_json(c)},
                              {"filled_faces", filled},
                              {"metrics", metrics_json(metrics)}});
      add_repairs(impl->repairs, c.repairs);
      res.source_seam_edges += c.source_seams.size();
      res.seam_edges += c.atlas.seam_edges.size();
      res.charts += c.atlas.num_charts;
      res.added_edges += c.added_edges;
      res.kept_edges += c.keep_edges.size();
      res.forbidden_edges += c.forbid_edges.size();
      res.forced_edges += c.atlas_report.forced_edges.size();
      res.triangles += c.mesh.num_tris();
      distortion += metrics.distortion * c.mesh.num_tris();
      angle += metrics.angle_preservation * c.mesh.num_tris();
      if (!metrics.valid() && res.valid) res.validity = label + ": " + validity_summary(metrics);
      res.valid = res.valid && metrics.valid();
    }
    res.distortion = res.triangles ? distortion / res.triangles : 0;  // triangle-weighted means
    res.angle_preservation = res.triangles ? angle / res.triangles : 0;
    if (res.valid) res.validity = "valid";
    res.validity = std::to_string(asset.meshes().size()) + " meshes" +
                   (groups.size() < asset.meshes().size() ? " in " + std::to_string(groups.size()) + " atlases" : "") +
                   ", " + res.validity;
    res.repairs = impl->repairs.summary();
    GltfWriteOptions wo;
    wo.uv_set = options.uv_set;
    wo.binary = options.binary;
    wo.image_uri_prefix = image_uri_prefix(path, options.output_dir);
    impl->bytes = asset.write(wo, &impl->write_report);
    rep.progress(Stage::kDone, 100);
  });
  if (e) return e;
  out->reset(new GltfCut(std::move(impl)));
  return {};
}

const FileCutSummary& GltfCut::summary() const { return impl_->summary; }
const std::string& GltfCut::asset() const { return impl_->bytes; }

Error GltfCut::report_json(const std::string& output_path, std::string* out) const {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  return guarded_io([&] {
    const GltfWriteReport& w = impl_->write_report;
    json j = {{"input", impl_->input},
              {"output", output_path},
              {"seams_from", impl_->summary.seams_from},
              {"repairs", repair_report_json(impl_->repairs)},
              {"meshes", impl_->meshes},
              {"gltf", {{"uv_set", impl_->uv_set},
                        {"primitives_rewritten", w.primitives_rewritten},
                        {"vertices_in", w.vertices_in},
                        {"vertices_out", w.vertices_out},
                        {"split_vertices", w.split_vertices},
                        {"bytes", w.bytes}}}};
    *out = j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  });
}

// ─── seams and metrics of existing UVs ─────────────────────────────────────

Error uv_seams_file(const std::string& path, const UvSeamsOptions& options, UvSeams* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  UvSeams r;
  Error e = guarded_io([&] {
    MeshFile file;
    if (Error le = load_mesh_file(path, &file)) throw Failure{le.status, le.message};
    const InputMesh in = to_input_mesh(file);
    BuildOptions opt;
    opt.weld_tolerance = options.weld_tolerance;
    RepairReport rep;
    const Mesh mesh = build_mesh(in, opt, &rep);
    if (!mesh.has_uv) fail(Status::kInvalidMesh, path + ": the mesh has no texture coordinates");
    const std::vector<int> seams = seam_edges_from_uv(mesh, options.uv_tolerance);
    const std::vector<Chain> chains = chaining_seams(mesh, seams);
    // In the input's ids (a welded vertex is named by its lowest id).
    json j = seams_json(mesh, seams, chains);
    std::vector<int> comp;
    j["mesh"] = {{"file", path},
                 {"vertices", mesh.num_vertices()},
                 {"triangles", mesh.num_tris()},
                 {"edges", mesh.edges.size()},
                 {"components", connected_components(mesh, comp)},
                 {"repairs", repair_report_json(rep)}};
    if (options.parts) {
      json p = parts_json(in, mesh, chains);
      p["chains"] = j["chains"];
      r.parts_json = p.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
    }
    r.seams_json = j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
    r.repairs = rep.summary();
    r.seam_edges = seams.size();
    r.chains = chains.size();
    r.loops = static_cast<size_t>(std::count_if(chains.begin(), chains.end(), [](const Chain& c) { return c.loop; }));
  });
  if (e) return e;
  *out = std::move(r);
  return {};
}

namespace {

// glTF input: the metrics of each glTF mesh's own UV set (each mesh has its
// own [0,1] square, so meshes are measured one by one).
std::string evaluate_gltf(const std::string& path, const EvalOptions& a) {
  const GltfAsset asset = GltfAsset::read(path, a.uv_set);
  const std::string set = "TEXCOORD_" + std::to_string(a.uv_set);
  json meshes = json::array();
  std::ostringstream o;
  o << "seamgen eval: " << path << " (" << set << ")\n";
  size_t measured = 0;
  for (const GltfMesh& gm : asset.meshes()) {
    const std::string label = "mesh " + std::to_string(gm.mesh) + (gm.name.empty() ? "" : " \"" + gm.name + "\"");
    if (!gm.soup.has_uv) {
      meshes.push_back({{"mesh", gm.mesh}, {"name", gm.name}, {"has_uv", false}});
      o << "\n" << label << ": no " << set << "\n";
      continue;
    }
    BuildOptions opt;
    opt.weld_tolerance = a.weld_tolerance;
    RepairReport rep;
    const Mesh mesh = build_mesh(gm.soup, opt, &rep);
    MetricsOptions mo;
    mo.uv_tolerance = a.uv_tolerance;
    mo.overlaps = a.overlaps;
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
  if (!measured) fail(Status::kInvalidMesh, path + ": no mesh has " + set);
  if (a.json) return json({{"file", path}, {"uv_set", a.uv_set}, {"meshes", meshes}}).dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  return o.str();
}

}  // namespace

Error evaluate_file(const std::string& path, const EvalOptions& a, std::string* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  std::string text;
  Error e = guarded_io([&] {
    if (::seamgen::is_gltf_path(path)) {
      text = evaluate_gltf(path, a);
      return;
    }
    MeshFile file;
    if (Error le = load_mesh_file(path, &file)) throw Failure{le.status, le.message};
    const InputMesh in = to_input_mesh(file);
    if (!in.has_uv) fail(Status::kInvalidMesh, path + ": the mesh has no texture coordinates");
    BuildOptions opt;
    opt.weld_tolerance = a.weld_tolerance;
    RepairReport rep;
    const Mesh mesh = build_mesh(in, opt, &rep);
    MetricsOptions mo;
    mo.uv_tolerance = a.uv_tolerance;
    mo.overlaps = a.overlaps;
    const UvMetrics m = compute_metrics(mesh, mo);
    size_t input_faces_without_uv = 0;
    for (size_t f = 0; f < in.num_faces(); ++f)
      for (uint32_t c = in.face_offsets[f]; c < in.face_offsets[f + 1]; ++c)
        if (!in.corner_has_uv[c]) {
          ++input_faces_without_uv;
          break;
        }
    if (a.json) {
      json j;
      j["file"] = path;
      j["input_faces"] = in.num_faces();
      j["input_faces_without_uv"] = input_faces_without_uv;
      j["repairs"] = repair_report_json(rep);
      j["metrics"] = metrics_json(m, a.per_chart);
      text = j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
      return;
    }
    std::ostringstream o;
    o << "seamgen eval: " << path << "\n";
    o << "  " << rep.summary() << "\n";
    o << "  input faces without UV: " << input_faces_without_uv << " of " << in.num_faces() << "\n";
    o << metrics_table(m);
    text = o.str();
  });
  if (e) return e;
  *out = std::move(text);
  return {};
}

Error preview_file(const std::string& path, const PreviewFileOptions& a, std::string* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  std::string png;
  Error e = guarded_io([&] {
    if (a.up_axis < -1 || a.up_axis > 2)
      fail(Status::kInvalidArgument, "up_axis must be -1 (by the file's format), 0, 1 or 2");
    InputMesh in;
    if (::seamgen::is_gltf_path(path)) {
      const GltfAsset asset = GltfAsset::read(path, a.uv_set);
      for (const GltfMesh& gm : asset.meshes()) {  // all meshes, one soup
        if (!gm.soup.has_uv) continue;
        const int64_t base = static_cast<int64_t>(in.positions.size());
        in.positions.insert(in.positions.end(), gm.soup.positions.begin(), gm.soup.positions.end());
        for (size_t f = 0; f < gm.soup.num_faces(); ++f) {
          std::vector<int64_t> verts;
          std::vector<Vec2> uvs;
          for (uint32_t c = gm.soup.face_offsets[f]; c < gm.soup.face_offsets[f + 1]; ++c) {
            verts.push_back(base + gm.soup.corner_vertex[c]);
            uvs.push_back(gm.soup.corner_uv[c]);
          }
          in.add_face(verts, uvs);
        }
      }
    } else {
      MeshFile file;
      if (Error le = load_mesh_file(path, &file)) throw Failure{le.status, le.message};
      in = to_input_mesh(file);
    }
    if (!in.has_uv) fail(Status::kInvalidMesh, path + ": the mesh has no texture coordinates");
    BuildOptions opt;
    opt.weld_tolerance = a.weld_tolerance;
    RepairReport rep;
    const Mesh mesh = build_mesh(in, opt, &rep);
    std::vector<int> chart;
    uv_charts(mesh, chart, a.uv_tolerance);
    PreviewOptions po;
    po.title = std::filesystem::path(path).filename().string();
    po.up_axis = a.up_axis < 0 ? default_up_axis(path) : a.up_axis;
    png = render_preview_png(mesh, mesh.tri_uv, chart, chaining_seams(mesh, seam_edges_from_uv(mesh, a.uv_tolerance)),
                             po);
  });
  if (e) return e;
  *out = std::move(png);
  return {};
}

// ─── weights files ─────────────────────────────────────────────────────────

Error describe_weights(const std::string& path, bool verify, std::string* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  std::string text;
  Error e = guarded_io([&] {
    weights::OpenOptions opt;
    opt.metadata_only = !verify;
    auto r = weights::WeightsFile::open(path, opt);
    if (!r.ok()) fail(Status::kFormat, r.status().message());
    std::ostringstream o;
    weights::describe(*r, o);
    text = o.str();
  });
  if (e) return e;
  *out = std::move(text);
  return {};
}

}  // namespace seamgen::api
