// The public C++ API (seamgen/seamgen.h) over the engine: copy and validate
// the caller's arrays, repair (build_mesh), seams (the model per connected
// component, the input UVs or given edges), atlas, metrics, and every result
// carried back to input vertex and triangle ids. The pipeline itself
// (detail::cut_mesh, api_internal.h) also serves the file API (api_io.cc).
#include "seamgen/seamgen.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <new>
#include <set>
#include <sstream>

#include "atlas/atlas.h"
#include "base/error.h"
#include "model/generate.h"
#include "mesh/mesh.h"
#include "eval/metrics.h"
#include "model/model.h"
#include "seams/seams.h"
#include "api/api_internal.h"
#include "atlas/input_uvs.h"

namespace seamgen::api {

const char* status_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kInvalidMesh: return "invalid mesh";
    case Status::kIo: return "i/o error";
    case Status::kFormat: return "format error";
    case Status::kCancelled: return "cancelled";
    case Status::kInternal: return "internal error";
  }
  return "unknown status";
}

const char* stage_string(Stage s) {
  switch (s) {
    case Stage::kPrepare: return "prepare";
    case Stage::kSeams: return "seams";
    case Stage::kAtlas: return "atlas";
    case Stage::kMetrics: return "metrics";
    case Stage::kDone: return "done";
  }
  return "unknown stage";
}

const char* version() { return "0.1.0"; }

const char* default_model_name() { return ::seamgen::default_model_source(); }

ByteRange default_model_read_bytes() {
  try {
    const auto b = ::seamgen::default_model_read_bytes();
    if (!b.empty()) return {b.data(), b.size()};
  } catch (...) {  // the model's own errors come from Engine::create
  }
  return {};
}

namespace detail {

[[noreturn]] void fail(Status s, std::string msg) { throw Failure{s, std::move(msg)}; }

Status from_engine(ErrorCode c) {
  switch (c) {
    case ErrorCode::kIo: return Status::kIo;
    case ErrorCode::kFormat: return Status::kFormat;
    case ErrorCode::kInvalidMesh: return Status::kInvalidMesh;
    case ErrorCode::kInvalidArgument: return Status::kInvalidArgument;
    case ErrorCode::kInternal: return Status::kInternal;
  }
  return Status::kInternal;
}

void Reporter::progress(Stage s, double pct) {
  stage_.store(static_cast<int>(s));
  if (!o_.progress) return;
  std::lock_guard<std::mutex> lock(mu_);
  pct = std::clamp(std::max(pct, last_), 0.0, 100.0);
  last_ = pct;
  bool go = false;
  try {
    go = o_.progress(s, pct);
  } catch (...) {
    go = false;  // a throwing callback cancels
  }
  if (!go && s != Stage::kDone) cancelled_.store(true);
}

void Reporter::check() const {
  if (cancelled())
    fail(Status::kCancelled, std::string("cancelled by the progress callback (stage ") +
                                 stage_string(static_cast<Stage>(stage_.load())) + ")");
}

void Reporter::log(LogLevel level, const std::string& msg) {
  if (!o_.log) return;
  std::lock_guard<std::mutex> lock(mu_);
  try {
    o_.log(level, msg);
  } catch (...) {
  }
}

}  // namespace detail

namespace {

using detail::fail;
using detail::Failure;
using detail::from_engine;
using detail::Reporter;

using detail::guarded;

size_t real_size(RealType t) { return t == RealType::kFloat64 ? 8 : 4; }
size_t index_size(IndexType t) {
  switch (t) {
    case IndexType::kUInt16: return 2;
    case IndexType::kInt64: return 8;
    default: return 4;
  }
}

double read_real(const unsigned char* p, RealType t) {
  if (t == RealType::kFloat64) {
    double d;
    std::memcpy(&d, p, 8);
    return d;
  }
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

int64_t read_index(const unsigned char* p, IndexType t) {
  switch (t) {
    case IndexType::kUInt16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case IndexType::kInt32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case IndexType::kInt64: {
      int64_t v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Stride of `count` elements of `elem` bytes; checks the span fits in memory.
size_t checked_stride(const char* what, size_t stride, size_t elem, size_t count) {
  if (stride == 0) stride = elem;
  if (stride < elem)
    fail(Status::kInvalidArgument, std::string(what) + " stride " + std::to_string(stride) +
                                       " is smaller than one element (" + std::to_string(elem) + " bytes)");
  if (count > 0 && stride > std::numeric_limits<size_t>::max() / count)
    fail(Status::kInvalidArgument, std::string(what) + ": count × stride overflows");
  return stride;
}

std::string fmt3(double a, double b, double c) {
  std::ostringstream s;
  s << "(" << a << ", " << b << ", " << c << ")";
  return s.str();
}

// The caller's arrays as an InputMesh (one face per triangle, corners 3t+k),
// validated: types, strides, counts, finite positions and UVs, indices in
// range.
InputMesh copy_input(const MeshInput& m) {
  const int pt = static_cast<int>(m.position_type), it = static_cast<int>(m.index_type),
            ut = static_cast<int>(m.uv_type), ul = static_cast<int>(m.uv_layout);
  if (pt < 0 || pt > 1) fail(Status::kInvalidArgument, "position_type " + std::to_string(pt) + " is not a RealType");
  if (it < 0 || it > 3) fail(Status::kInvalidArgument, "index_type " + std::to_string(it) + " is not an IndexType");
  if (ul < 0 || ul > 2) fail(Status::kInvalidArgument, "uv_layout " + std::to_string(ul) + " is not a UvLayout");
  if (ul != 0 && (ut < 0 || ut > 1)) fail(Status::kInvalidArgument, "uv_type " + std::to_string(ut) + " is not a RealType");
  constexpr size_t kMaxVertices = std::numeric_limits<int32_t>::max() / 2;
  constexpr size_t kMaxTriangles = std::numeric_limits<int32_t>::max() / 6;
  if (m.vertex_count > kMaxVertices)
    fail(Status::kInvalidArgument, "vertex_count " + std::to_string(m.vertex_count) + " is above the limit " +
                                       std::to_string(kMaxVertices));
  if (m.triangle_count > kMaxTriangles)
    fail(Status::kInvalidArgument, "triangle_count " + std::to_string(m.triangle_count) + " is above the limit " +
                                       std::to_string(kMaxTriangles));
  if (m.triangle_count == 0) fail(Status::kInvalidMesh, "the mesh has no triangles");
  if (m.vertex_count == 0) fail(Status::kInvalidMesh, "the mesh has no vertices");
  if (!m.positions) fail(Status::kInvalidArgument, "positions is null");
  if (!m.indices) fail(Status::kInvalidArgument, "indices is null");
  const size_t ps = checked_stride("position", m.position_stride, 3 * real_size(m.position_type), m.vertex_count);
  const size_t ts = checked_stride("triangle", m.triangle_stride, 3 * index_size(m.index_type), m.triangle_count);

  InputMesh in;
  in.positions.resize(m.vertex_count);
  const auto* pp = static_cast<const unsigned char*>(m.positions);
  const size_t rs = real_size(m.position_type);
  for (size_t v = 0; v < m.vertex_count; ++v) {
    const unsigned char* p = pp + v * ps;
    Vec3 x{read_real(p, m.position_type), read_real(p + rs, m.position_type), read_real(p + 2 * rs, m.position_type)};
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
      fail(Status::kInvalidMesh, "vertex " + std::to_string(v) + ": position " + fmt3(x[0], x[1], x[2]) +
                                     " is not finite");
    in.positions[v] = x;
  }

  const bool with_uv = m.uv_layout != UvLayout::kNone;
  size_t us = 0;
  const auto* up = static_cast<const unsigned char*>(m.uvs);
  if (with_uv) {
    if (!m.uvs) fail(Status::kInvalidArgument, "uv_layout is set but uvs is null");
    const size_t n_uv = m.uv_layout == UvLayout::kPerVertex ? m.vertex_count : 3 * m.triangle_count;
    us = checked_stride("uv", m.uv_stride, 2 * real_size(m.uv_type), n_uv);
  }
  auto uv_at = [&](size_t i, const char* what, size_t id) {
    const unsigned char* p = up + i * us;
    const Vec2 u{read_real(p, m.uv_type), read_real(p + real_size(m.uv_type), m.uv_type)};
    if (!std::isfinite(u[0]) || !std::isfinite(u[1]))
      fail(Status::kInvalidMesh, std::string("uv of ") + what + " " + std::to_string(id) + " is not finite");
    return u;
  };

  const auto* ip = static_cast<const unsigned char*>(m.indices);
  const size_t is = index_size(m.index_type);
  const size_t nt = m.triangle_count;
  in.face_offsets.resize(nt + 1);
  in.corner_vertex.resize(3 * nt);
  in.corner_uv.assign(3 * nt, Vec2{0, 0});
  in.corner_has_uv.assign(3 * nt, with_uv ? 1 : 0);
  in.has_uv = with_uv;
  for (size_t t = 0; t < nt; ++t) {
    in.face_offsets[t] = static_cast<uint32_t>(3 * t);
    for (int k = 0; k < 3; ++k) {
      const int64_t v = read_index(ip + t * ts + k * is, m.index_type);
      if (v < 0 || static_cast<uint64_t>(v) >= m.vertex_count)
        fail(Status::kInvalidMesh, "triangle " + std::to_string(t) + ", corner " + std::to_string(k) +
                                       ": vertex index " + std::to_string(v) + " is out of range (" +
                                       std::to_string(m.vertex_count) + " vertices)");
      in.corner_vertex[3 * t + k] = v;
      if (with_uv)
        in.corner_uv[3 * t + k] = m.uv_layout == UvLayout::kPerVertex ? uv_at(static_cast<size_t>(v), "vertex", v)
                                                                     : uv_at(3 * t + k, "corner", 3 * t + k);
    }
  }
  in.face_offsets[nt] = static_cast<uint32_t>(3 * nt);
  return in;
}

}  // namespace

void detail::check_options(const CutOptions& o) {
  auto bad = [](const std::string& s) { fail(Status::kInvalidArgument, s); };
  const int src = static_cast<int>(o.seams);
  if (src < 0 || src > 2) bad("seams " + std::to_string(src) + " is not a SeamSource");
  if (o.seams == SeamSource::kModel && !o.greedy && !(o.temperature > 0 && std::isfinite(o.temperature)))
    bad("temperature must be > 0 (or use greedy decoding)");
  if (o.threads < 0) bad("threads must be >= 0");
  if (o.max_patch_tris < 0) bad("max_patch_tris must be >= 0");
  if (o.candidates < 1 || o.candidates > kMaxCandidates)
    bad("candidates must be in 1.." + std::to_string(kMaxCandidates));
  if (o.candidates > 1 && o.greedy) bad("candidates > 1 needs sampling (greedy decoding gives one seam set)");
  if (!(o.weld_tolerance >= 0 && o.weld_tolerance <= 0.1)) bad("weld_tolerance must be in [0, 0.1]");
  if (!(o.area_tolerance >= 0 && o.area_tolerance <= 0.1)) bad("area_tolerance must be in [0, 0.1]");
  if (!(o.uv_tolerance >= 0 && o.uv_tolerance <= 0.1)) bad("uv_tolerance must be in [0, 0.1]");
  if (!(o.margin >= 0 && o.margin <= 0.2)) bad("margin must be in [0, 0.2]");
  if (!(o.max_stretch > 0) || std::isnan(o.max_stretch)) bad("max_stretch must be > 0");
  if (o.flatten_iterations < 0) bad("flatten_iterations must be >= 0");
  if (!(o.keep_sharp_degrees >= 0 && o.keep_sharp_degrees <= 180)) bad("keep_sharp_degrees must be in [0, 180]");
  if (!(o.merge_slivers >= 0 && o.merge_slivers <= 1)) bad("merge_slivers must be in [0, 1]");
  if (!(o.merge_tiny >= 0 && o.merge_tiny <= 64)) bad("merge_tiny must be in [0, 64]");
  if (!(o.uv_scale >= 0) || !std::isfinite(o.uv_scale)) bad("uv_scale must be >= 0");
  if (!(o.pack_splits >= 0 && o.pack_splits <= 16)) bad("pack_splits must be in [0, 16]");
}

namespace {

// Undirected Mesh edges as sorted, unique pairs of representative input ids.
std::vector<uint32_t> input_pairs(const Mesh& mesh, const std::vector<int>& edges) {
  std::set<std::pair<uint32_t, uint32_t>> s;
  for (int e : edges) {
    const uint32_t a = static_cast<uint32_t>(mesh.vertex_input[mesh.edges[e][0]]);
    const uint32_t b = static_cast<uint32_t>(mesh.vertex_input[mesh.edges[e][1]]);
    s.insert({std::min(a, b), std::max(a, b)});
  }
  std::vector<uint32_t> out;
  out.reserve(2 * s.size());
  for (const auto& [a, b] : s) {
    out.push_back(a);
    out.push_back(b);
  }
  return out;
}

// Mesh edges of the given input vertex id pairs (every edge between copies
// of the two positions).
// With `file` set, messages name that file and the mesh file (`input`) as
// `seamgen cut --seams-from` does; else the pair by its index and `what`.
std::vector<int> edges_from_pairs(const InputMesh& in, const Mesh& mesh,
                                  const std::vector<std::array<uint32_t, 2>>& pairs, const std::string& file,
                                  const std::string& input, const std::string& what = "seam edge") {
  std::vector<std::vector<int>> by_rep(in.positions.size());
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const int r = mesh.vertex_input[v];
    if (r >= 0 && static_cast<size_t>(r) < by_rep.size()) by_rep[r].push_back(static_cast<int>(v));
  }
  auto copies = [&](size_t i, uint32_t v) -> const std::vector<int>& {
    if (v >= in.positions.size())
      fail(Status::kInvalidArgument,
           file.empty() ? what + " " + std::to_string(i) + ": vertex " + std::to_string(v) + " is out of range (" +
                              std::to_string(in.positions.size()) + " vertices)"
                        : file + ": vertex " + std::to_string(v) + " is not a vertex of " + input +
                              " (it has " + std::to_string(in.positions.size()) + ")");
    const int mv = mesh.input_to_vertex[v];
    if (mv < 0)
      fail(Status::kInvalidArgument,
           file.empty() ? what + " " + std::to_string(i) + ": vertex " + std::to_string(v) +
                              " is used by no triangle that survived repair"
                        : file + ": vertex " + std::to_string(v) + " is used by no face that survived repair");
    return by_rep[mesh.vertex_input[mv]];
  };
  std::set<int> edges;
  for (size_t i = 0; i < pairs.size(); ++i) {
    bool found = false;
    for (int x : copies(i, pairs[i][0]))
      for (int y : copies(i, pairs[i][1])) {
        const int e = mesh.find_edge(x, y);
        if (e >= 0) {
          edges.insert(e);
          found = true;
        }
      }
    if (!found)
      fail(Status::kInvalidArgument,
           (file.empty() ? what + " " + std::to_string(i) + " (" : file + ": seam edge (") +
               std::to_string(pairs[i][0]) + ", " + std::to_string(pairs[i][1]) + ") is not an edge of the mesh");
  }
  return {edges.begin(), edges.end()};
}

// The atlas options of a cut (without its constraints).
AtlasOptions atlas_options(const CutOptions& o) {
  AtlasOptions ao;
  ao.margin = o.margin;
  ao.max_stretch = o.max_stretch;
  ao.flatten_iterations = o.flatten_iterations;
  ao.keep_holes = o.keep_holes;
  ao.rotate_charts = o.rotate_charts;
  ao.merge_slivers = o.merge_slivers;
  // Given seams (edges, the mesh's UVs) are the user's own: only the model's
  // lose their tiny charts.
  ao.merge_tiny = o.seams == SeamSource::kModel ? o.merge_tiny : 0;
  ao.uv_scale = o.uv_scale;
  ao.pack_splits = o.pack_splits;
  ao.straighten_strips = o.straighten_strips;
  return ao;
}

// The six criteria of CutOptions::candidates, lower is better: one
// candidate's seams (part vertex ids) flattened into an atlas of the part
// alone (the cut's atlas options, its own scale), measured as
// compute_metrics measures any atlas (no overlap test: the atlas is valid
// by construction), each on a step: distortions and 1 − compactness 0.01,
// seam length / √area 0.1, jaggedness 0.005.
std::vector<double> candidate_criteria(const Mesh& part, const std::vector<Chain>& chains, const CutOptions& o) {
  AtlasOptions ao = atlas_options(o);
  ao.uv_scale = 0;
  AtlasReport ar;
  const Atlas a = build_atlas(part, chain_edges(part, chains), ao, &ar);
  Mesh uvd = part;
  uvd.tri_uv = a.tri_uv;
  uvd.tri_has_uv.assign(part.num_tris(), 1);
  uvd.has_uv = true;
  MetricsOptions mo;
  mo.overlaps = false;
  const UvMetrics m = compute_metrics(uvd, mo);
  // Each criterion on a fixed step, so that differences no user would see
  // (distortion 1.002 against 1.004) tie instead of deciding a rank.
  auto step = [](double v, double q) { return std::isfinite(v) ? std::round(v / q) * q : v; };
  return {step(m.distortion, 0.01), step(1 - m.angle_preservation, 0.01), static_cast<double>(m.charts),
          step(m.seam_length_per_sqrt_area, 0.1), step(1 - m.compactness, 0.01), step(m.jaggedness, 0.005)};
}

// The model's seams (every connected component decoded on its own, in
// parallel: generate_seams), the kept seams decoded first and the forbidden
// ones masked out; with candidates > 1 each part's best of K, every
// candidate's scores appended to *candidates.
std::vector<int> model_seam_edges(const Model& model, const Mesh& mesh, const CutOptions& o, Reporter& rep,
                                  const std::vector<int>& keep, const std::vector<int>& forbid, int* components,
                                  double p0, double p1, std::vector<CandidateScore>* candidates) {
  GenerateOptions go;
  go.candidates = o.candidates;
  if (o.candidates > 1)
    go.score = [&o](const Mesh& part, const std::vector<Chain>& chains) { return candidate_criteria(part, chains, o); };
  go.seed = o.seed;
  go.temperature = o.temperature;
  go.greedy = o.greedy;
  go.threads = o.threads;
  go.max_patch_tris = o.max_patch_tris;
  go.keep_edges = keep;
  go.forbid_edges = forbid;
  go.progress = [&](double done) {
    rep.progress(Stage::kSeams, p0 + (p1 - p0) * done);
    return !rep.cancelled();
  };
  const GenerateResult r = generate_seams(model, mesh, go);
  *components = r.stats.components;
  for (const PartSeams& p : r.parts)
    for (size_t j = 0; j < p.candidates.size(); ++j) {
      const PartSeams::Candidate& c = p.candidates[j];
      CandidateScore s;
      s.component = p.component;
      s.candidate = static_cast<int>(j);
      s.seed = c.seed;
      s.seam_edges = c.seam_edges;
      if (c.criteria.size() == 6) {
        s.distortion = c.criteria[0];
        s.angle_distortion = c.criteria[1];
        s.charts = static_cast<int>(c.criteria[2]);
        s.seam_length_per_sqrt_area = c.criteria[3];
        s.compactness = 1 - c.criteria[4];
        s.jaggedness = c.criteria[5];
      }
      s.rank_sum = c.rank_sum;
      s.chosen = static_cast<int>(j) == p.chosen;
      candidates->push_back(s);
    }
  if (!r.parts.empty() && o.candidates > 1) {
    int decoded = 0, changed = 0;
    for (const PartSeams& p : r.parts) {
      decoded += p.candidates.empty() ? 0 : 1;
      changed += p.chosen != 0 ? 1 : 0;
    }
    rep.log(LogLevel::kInfo, "best of " + std::to_string(o.candidates) + " on " + std::to_string(decoded) +
                                 " parts: another candidate than the first kept on " + std::to_string(changed) +
                                 " (scoring " + std::to_string(static_cast<int>(r.stats.score_ms)) + " ms)");
  }
  rep.check();
  if (r.stats.hit_t_max)
    rep.log(LogLevel::kWarning, std::to_string(r.stats.hit_t_max) + " of " + std::to_string(r.stats.components) +
                                    " parts stopped at the model's token limit (their seams may be incomplete)");
  return chain_edges(mesh, r.chains());
}

// The user's constraints as Mesh edges: kept (interior edges only: keep_seams,
// the sharp edges, the input UVs' seams) and forbidden, sorted. An edge both
// given as kept and as forbidden is an error; a sharp or UV-seam edge that
// is forbidden is not kept.
void constraint_edges(const InputMesh& in, const Mesh& mesh, const CutOptions& o, const detail::Names& names,
                      std::vector<int>& keep, std::vector<int>& forbid) {
  keep.clear();
  forbid.clear();
  if (o.keep_seams.empty() && o.forbid_seams.empty() && !(o.keep_sharp_degrees > 0) && !o.keep_uv_seams) return;
  std::vector<uint8_t> flag(mesh.edges.size(), 0);  // 1 kept, 2 forbidden
  for (int e : edges_from_pairs(in, mesh, o.forbid_seams, names.forbid, names.input, "forbidden seam edge"))
    flag[e] = 2;
  for (int e : edges_from_pairs(in, mesh, o.keep_seams, names.keep, names.input, "kept seam edge")) {
    if (flag[e] == 2) {
      const uint32_t a = static_cast<uint32_t>(mesh.vertex_input[mesh.edges[e][0]]);
      const uint32_t b = static_cast<uint32_t>(mesh.vertex_input[mesh.edges[e][1]]);
      fail(Status::kInvalidArgument, "edge (" + std::to_string(std::min(a, b)) + ", " + std::to_string(std::max(a, b)) +
                                         ") is both kept" + (names.keep.empty() ? "" : " (" + names.keep + ")") +
                                         " and forbidden" + (names.forbid.empty() ? "" : " (" + names.forbid + ")"));
    }
    flag[e] = 1;
  }
  if (o.keep_sharp_degrees > 0)
    for (size_t e = 0; e < mesh.edges.size(); ++e)
      if (!flag[e] && !mesh.is_boundary_edge(static_cast<int>(e)) &&
          ::seamgen::dihedral_degrees(mesh, static_cast<int>(e)) > o.keep_sharp_degrees)
        flag[e] = 1;
  if (o.keep_uv_seams) {
    if (!mesh.has_uv)
      fail(Status::kInvalidMesh, (names.input.empty() ? std::string() : names.input + ": ") +
                                     "keeping the UV seams (--keep-uv-seams), but the mesh has no UVs");
    for (int e : seam_edges_from_uv(mesh, o.uv_tolerance))
      if (!flag[e]) flag[e] = 1;
  }
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    if (flag[e] == 1 && !mesh.is_boundary_edge(static_cast<int>(e))) keep.push_back(static_cast<int>(e));
    if (flag[e] == 2) forbid.push_back(static_cast<int>(e));
  }
}

// Per input triangle: UVs and chart from its Mesh triangle; a dropped one
// gets them by the rule of atlas/input_uvs.h (the same as the OBJ and glTF
// writers').
void map_uvs(const InputMesh& in, const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
             const std::vector<int>& tri_chart, std::vector<double>& corner_uvs, std::vector<int32_t>& tri_out) {
  const size_t nt = in.num_faces();
  corner_uvs.assign(6 * nt, 0.0);
  tri_out.assign(nt, -1);
  std::vector<uint8_t> kept(nt, 0);
  for (size_t t = 0; t < mesh.num_tris(); ++t) {
    const int f = mesh.tri_input_face[t];
    kept[f] = 1;
    tri_out[f] = tri_chart[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = mesh.tri_input_corner[t][k];
      corner_uvs[2 * c] = tri_uv[t][k][0];
      corner_uvs[2 * c + 1] = tri_uv[t][k][1];
    }
  }
  if (std::all_of(kept.begin(), kept.end(), [](uint8_t k) { return k != 0; })) return;
  const InputUvFill filler(mesh, tri_uv, tri_chart);
  for (size_t f = 0; f < nt; ++f) {
    if (kept[f]) continue;
    Vec2 uv[3] = {{0, 0}, {0, 0}, {0, 0}};
    uint8_t set[3] = {0, 0, 0};
    tri_out[f] = filler.fill(&in.corner_vertex[3 * f], 3, -1, uv, set);
    for (int k = 0; k < 3; ++k) {
      corner_uvs[6 * f + 2 * k] = uv[k][0];
      corner_uvs[6 * f + 2 * k + 1] = uv[k][1];
    }
  }
}

// corner_edge_seam[3f + k]: the input edge corner k → k+1 of triangle f is
// one of `seams` (Mesh edge ids).
std::vector<uint8_t> corner_seams(const InputMesh& in, const Mesh& mesh, const std::vector<int>& seams) {
  std::vector<uint8_t> is_seam(mesh.edges.size(), 0);
  for (int e : seams) is_seam[e] = 1;
  std::vector<uint8_t> out(3 * in.num_faces(), 0);
  for (size_t t = 0; t < mesh.num_tris(); ++t) {
    const uint32_t base = 3 * static_cast<uint32_t>(mesh.tri_input_face[t]);
    for (int j = 0; j < 3; ++j) {
      const uint32_t a = mesh.tri_input_corner[t][j] - base, b = mesh.tri_input_corner[t][(j + 1) % 3] - base;
      const uint32_t k = (a + 1) % 3 == b ? a : b;  // b → a when the triangle was re-wound
      out[base + k] = is_seam[mesh.tri_edges[t][j]];
    }
  }
  return out;
}

Metrics metrics_of(const UvMetrics& m, double utilisation) {
  Metrics r;
  r.charts = m.charts;
  r.distortion = m.distortion;
  r.angle_preservation = m.angle_preservation;
  r.compactness = m.compactness;
  r.convexity = m.convexity;
  r.seam_length_per_sqrt_area = m.seam_length_per_sqrt_area;
  r.jaggedness = m.jaggedness;
  r.utilisation = utilisation;
  r.faces_without_uv = m.faces_without_uv;
  r.zero_area_uv = m.zero_area_uv;
  r.flipped = m.flipped;
  r.overlap_pairs = m.overlap_pairs;
  r.non_disk_charts = m.non_disk_charts;
  r.valid = m.valid();
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void detail::cut_mesh(const Model* model, const InputMesh& in, const CutOptions& o, Reporter& rep,
                      const Names& names, Cut& out) {
  BuildOptions bo;
  bo.weld_tolerance = o.weld_tolerance;
  bo.area_tolerance = o.area_tolerance;
  RepairReport& rr = out.repairs;
  out.mesh = build_mesh(in, bo, &rr);
  const Mesh& mesh = out.mesh;
  rep.log(LogLevel::kInfo, "repairs: " + rr.summary());
  if (rr.changed_topology())
    rep.log(LogLevel::kWarning, "the mesh was not manifold or consistently wound; it was repaired (" +
                                    std::to_string(rr.flipped_faces) + " re-wound, " +
                                    std::to_string(rr.split_vertices) + " vertices split)");
  {
    std::vector<int> comp;
    out.components = connected_components(mesh, comp);
  }
  rep.progress(Stage::kPrepare, 5);
  rep.check();

  // Reuse the input's UVs when they already form a valid atlas.
  if (o.reuse_valid_uvs && mesh.has_uv &&
      std::all_of(in.corner_has_uv.begin(), in.corner_has_uv.end(), [](uint8_t h) { return h != 0; }) &&
      std::all_of(mesh.tri_has_uv.begin(), mesh.tri_has_uv.end(), [](uint8_t h) { return h != 0; })) {
    const AtlasCheck chk = check_atlas(mesh, mesh.tri_uv);
    if (chk.valid()) {
      rep.log(LogLevel::kInfo, "the input UVs form a valid atlas; kept");
      rep.progress(Stage::kAtlas, 60);
      out.reused = true;
      return;
    }
    rep.log(LogLevel::kInfo, "the input UVs are not a valid atlas (" + chk.first_problem + "); cutting anew");
  }

  // Seams.
  rep.progress(Stage::kSeams, 5);
  std::vector<int>& seams = out.source_seams;
  constraint_edges(in, mesh, o, names, out.keep_edges, out.forbid_edges);
  std::string source;
  switch (o.seams) {
    case SeamSource::kModel: {
      if (!model) fail(Status::kInvalidArgument, "seams from the model, but no engine was given");
      int n = 0;
      seams = model_seam_edges(*model, mesh, o, rep, out.keep_edges, out.forbid_edges, &n, 5, 60, &out.candidates);
      source = "the model (" + std::to_string(n) + " parts)";
      break;
    }
    case SeamSource::kInputUvs:
      if (!names.no_uvs.empty() && !mesh.has_uv) fail(Status::kInvalidMesh, names.no_uvs);
      seams = seam_edges_from_uv(mesh, o.uv_tolerance);
      source = "the input UVs";
      break;
    case SeamSource::kEdges:
      seams = edges_from_pairs(in, mesh, o.seam_edges, names.edges, names.input);
      source = "the given edges";
      break;
  }
  if (!out.keep_edges.empty() || !out.forbid_edges.empty()) {
    // Kept seams are seams; forbidden ones are not (the atlas cuts one only
    // where a chart cannot be flattened otherwise).
    std::vector<int> merged;
    std::set_union(seams.begin(), seams.end(), out.keep_edges.begin(), out.keep_edges.end(), std::back_inserter(merged));
    seams.clear();
    std::set_difference(merged.begin(), merged.end(), out.forbid_edges.begin(), out.forbid_edges.end(),
                        std::back_inserter(seams));
    rep.log(LogLevel::kInfo, std::to_string(out.keep_edges.size()) + " kept and " +
                                 std::to_string(out.forbid_edges.size()) + " forbidden seam edges");
  }
  rep.log(LogLevel::kInfo, std::to_string(seams.size()) + " seam edges from " + source);
  rep.progress(Stage::kSeams, 60);
  rep.check();

  // Atlas.
  AtlasOptions ao = atlas_options(o);
  ao.keep_edges = out.keep_edges;
  ao.forbid_edges = out.forbid_edges;
  AtlasReport& arep = out.atlas_report;
  out.atlas = build_atlas(mesh, seams, ao, &arep);
  const Atlas& atlas = out.atlas;
  for (const std::string& note : arep.notes) rep.log(LogLevel::kDebug, "atlas: " + note);
  if (arep.margin_used < o.margin) {
    std::ostringstream m;
    m << "atlas: " << atlas.num_charts << " charts do not fit with margin " << o.margin << "; packed with "
      << arep.margin_used;
    rep.log(LogLevel::kWarning, m.str());
  }
  out.added_edges = arep.added_disk_edges + arep.added_boundary_edges + arep.added_stretch_edges +
                    arep.added_pack_edges;
  rep.log(LogLevel::kInfo, "atlas: " + std::to_string(atlas.num_charts) + " charts, " +
                               std::to_string(out.added_edges) + " edges added, utilisation " +
                               std::to_string(arep.utilisation));
  rep.progress(Stage::kAtlas, 95);
  rep.check();

  if (o.compute_metrics) {
    Mesh uvd = mesh;
    uvd.tri_uv = atlas.tri_uv;
    uvd.tri_has_uv.assign(mesh.num_tris(), 1);
    uvd.has_uv = true;
    // No overlap test: build_atlas returns an atlas only once check_atlas
    // ran the same test on these very UVs and found none (every triangle
    // counter-clockwise and above the zero-area threshold, as metrics test
    // them), so it would find none again. `seamgen eval` of the written
    // file still tests them.
    MetricsOptions mo;
    mo.overlaps = false;
    out.metrics = compute_metrics(uvd, mo);
    if (!out.metrics.valid())
      rep.log(LogLevel::kWarning, "the atlas failed its validity check (flipped " +
                                      std::to_string(out.metrics.flipped) + ", overlaps " +
                                      std::to_string(out.metrics.overlap_pairs) + ")");
    rep.progress(Stage::kMetrics, 100);
    rep.check();
  }
}

void Engine::Impl::run(const MeshInput& m, const CutOptions& o, CutResult& res) const {
  const auto t0 = std::chrono::steady_clock::now();
  Reporter rep(o);
  rep.progress(Stage::kPrepare, 0);
  rep.check();
  detail::check_options(o);
  if (o.seams == SeamSource::kInputUvs && m.uv_layout == UvLayout::kNone)
    fail(Status::kInvalidArgument, "seams from the input UVs, but the mesh has no UVs");
  const InputMesh in = copy_input(m);
  detail::Cut cut;
  detail::cut_mesh(model.get(), in, o, rep, {}, cut);
  const Mesh& mesh = cut.mesh;
  const RepairReport& rr = cut.repairs;
  res.vertex_count = m.vertex_count;
  res.triangle_count = m.triangle_count;
  res.repairs = {rr.unreferenced_vertices, rr.welded_vertices, rr.degenerate_faces, rr.duplicate_faces,
                 rr.double_sided_faces,     rr.flipped_faces,   rr.nonmanifold_edges, rr.split_vertices,
                 rr.triangles};
  res.components = cut.components;

  if (cut.reused) {
    std::vector<int> tri_chart;
    res.chart_count = uv_charts(mesh, tri_chart, o.uv_tolerance);
    const std::vector<int> seams = seam_edges_from_uv(mesh, o.uv_tolerance);
    std::vector<double> unused;
    map_uvs(in, mesh, mesh.tri_uv, tri_chart, unused, res.triangle_chart);
    res.corner_uvs.resize(6 * in.num_faces());
    for (size_t c = 0; c < in.corner_uv.size(); ++c) {
      res.corner_uvs[2 * c] = in.corner_uv[c][0];
      res.corner_uvs[2 * c + 1] = in.corner_uv[c][1];
    }
    res.seam_edges = input_pairs(mesh, seams);
    res.source_seam_edges = res.seam_edges;
    res.corner_edge_seam = corner_seams(in, mesh, seams);
    res.reused_input_uvs = true;
    res.added_edges = 0;
    rep.check();
    if (o.compute_metrics) {
      rep.progress(Stage::kMetrics, 95);
      res.metrics = metrics_of(compute_metrics(mesh, MetricsOptions{o.uv_tolerance, true}), 0.0);
    }
    res.seconds = seconds_since(t0);
    rep.progress(Stage::kDone, 100);
    return;
  }

  const Atlas& atlas = cut.atlas;
  map_uvs(in, mesh, atlas.tri_uv, atlas.tri_chart, res.corner_uvs, res.triangle_chart);
  res.chart_count = atlas.num_charts;
  res.seam_edges = input_pairs(mesh, atlas.seam_edges);
  res.source_seam_edges = input_pairs(mesh, cut.source_seams);
  res.corner_edge_seam = corner_seams(in, mesh, atlas.seam_edges);
  res.reused_input_uvs = false;
  res.added_edges = cut.added_edges;
  res.kept_edge_count = cut.keep_edges.size();
  res.forbidden_edge_count = cut.forbid_edges.size();
  res.forced_edges = input_pairs(mesh, cut.atlas_report.forced_edges);
  res.candidates = cut.candidates;
  if (o.compute_metrics) res.metrics = metrics_of(cut.metrics, cut.atlas_report.utilisation);
  res.seconds = seconds_since(t0);
  rep.progress(Stage::kDone, 100);
}

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;

Error Engine::create(const EngineOptions& options, std::unique_ptr<Engine>* out) {
  if (!out) return {Status::kInvalidArgument, "out is null"};
  std::unique_ptr<Impl> impl = std::make_unique<Impl>();
  Error e = guarded([&] {
    ModelOptions mo;
    if (options.bf16_encoder) mo.encoder_math = EncoderMath::kBF16;
    if (options.weights_path.empty()) {
      impl->model = Model::default_model(mo.encoder_math);
      impl->source = default_model_label();
    } else {
      impl->model = Model::load(options.weights_path, mo);
      impl->source = options.weights_path;
    }
  });
  if (e) return e;
  out->reset(new Engine(std::move(impl)));
  return {};
}

Error Engine::cut(const MeshInput& mesh, const CutOptions& options, CutResult* result) const {
  if (!result) return {Status::kInvalidArgument, "result is null"};
  CutResult r;
  Error e = guarded([&] { impl_->run(mesh, options, r); });
  if (e) return e;
  *result = std::move(r);
  return {};
}

std::string Engine::model_summary() const { return impl_->source + ": " + impl_->model->summary(); }

Error cut(const MeshInput& mesh, const CutOptions& options, CutResult* result) {
  static std::mutex mu;
  static std::unique_ptr<Engine> engine;
  const Engine* e = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (!engine) {
      Error err = Engine::create({}, &engine);
      if (err) return err;
    }
    e = engine.get();
  }
  return e->cut(mesh, options, result);
}

}  // namespace seamgen::api
