// generate_seams: per-component features, encode and decode, in parallel
// over components with oneTBB (one Session per worker thread, reused).
#include "seamgen/generate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>

#include "seamgen/error.h"

namespace seamgen {

uint64_t component_seed(uint64_t seed, int component) {
  return seed + static_cast<uint64_t>(component) * 0x9E3779B97F4A7C15ULL;
}

PartInput PartFeatures::input() const {
  PartInput in;
  in.n_vertices = static_cast<int>(positions.size() / 3);
  in.positions = positions.data();
  in.normals = normals.data();
  in.ring_offsets = ring_offsets.data();
  in.ring = ring.data();
  in.points = points.data();
  in.n_points = static_cast<int>(points.size() / 6);
  in.faces = faces.data();
  in.n_faces = static_cast<int>(faces.size() / 3);
  return in;
}

PartFeatures part_features(const Mesh& part, int n_points, uint64_t point_seed) {
  const size_t n = part.num_vertices();
  PartFeatures f;
  if (n == 0) throw Error(ErrorCode::kInvalidMesh, "part has no vertices");
  // normalize_unit_box: centre on the box, longest side spans [-1, 1].
  Vec3 lo = part.positions[0], hi = part.positions[0];
  for (const Vec3& p : part.positions)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double scale = ext > 0 ? 2.0 / ext : 1.0;
  Mesh norm;
  norm.positions.resize(n);
  norm.tris = part.tris;
  for (size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) norm.positions[v][k] = (part.positions[v][k] - (lo[k] + hi[k]) / 2) * scale;
  const std::vector<Vec3> nrm = vertex_normals(norm);
  f.positions.resize(3 * n);
  f.normals.resize(3 * n);
  for (size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) {
      f.positions[3 * v + k] = static_cast<float>(norm.positions[v][k]);
      f.normals[3 * v + k] = static_cast<float>(nrm[v][k]);
    }
  f.ring_offsets = part.ring_offsets;
  f.ring = part.ring;
  f.faces.resize(3 * part.num_tris());
  for (size_t t = 0; t < part.num_tris(); ++t)
    for (int k = 0; k < 3; ++k) f.faces[3 * t + k] = part.tris[t][k];
  if (f.ring_offsets.size() != n + 1) throw Error(ErrorCode::kInternal, "part has no 1-ring table");
  const PointSample s = sample_surface(norm, n_points, point_seed);
  f.points.resize(6 * s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      f.points[6 * i + k] = static_cast<float>(s.points[i][k]);
      f.points[6 * i + 3 + k] = static_cast<float>(s.normals[i][k]);
    }
  return f;
}

std::vector<Chain> chains_from_tokens(const std::vector<int>& tokens) {
  std::vector<Chain> chains;
  Chain cur;
  auto flush = [&] {
    if (cur.verts.size() >= 2) {
      cur.loop = cur.verts.size() >= 4 && cur.verts.front() == cur.verts.back();
      chains.push_back(std::move(cur));
    }
    cur = Chain{};
  };
  for (int t : tokens) {
    if (t < kVertexToken) {
      flush();
      if (t == kEOS) return chains;
    } else {
      cur.verts.push_back(t - kVertexToken);
    }
  }
  flush();
  return chains;
}

std::vector<Chain> GenerateResult::chains() const {
  std::vector<Chain> all;
  for (const PartSeams& p : parts) all.insert(all.end(), p.chains.begin(), p.chains.end());
  return all;
}

namespace {

// One Session per thread, kept across calls (its KV cache, RoPE table and
// buffers are then allocated once per thread, not once per mesh) and
// replaced when a call uses another model or a larger t_max. Its buffers
// keep the size of the largest part this thread has decoded.
Session& thread_session(const Model& model, int t_cap) {
  struct Cached {
    uint64_t model_id = 0;
    std::unique_ptr<Session> session;
  };
  thread_local Cached cached;
  if (!cached.session || cached.model_id != model.instance_id() || cached.session->t_capacity() < t_cap) {
    cached.session.reset();
    cached.session = std::make_unique<Session>(model, t_cap);
    cached.model_id = model.instance_id();
  }
  return *cached.session;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void decode_component(const Model& model, Session& session, const Mesh& mesh, const std::vector<int>& comp,
                      const GenerateOptions& opt, PartSeams& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> to_mesh;
  const Mesh part = extract_component(mesh, comp, out.component, &to_mesh);
  out.n_vertices = static_cast<int>(part.num_vertices());
  out.n_tris = static_cast<int>(part.num_tris());
  out.seed = component_seed(opt.seed, out.component);
  const PartFeatures f = part_features(part, model.config().n_points, out.seed);
  session.encode(f.input());
  out.encode_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  DecodeOptions d;
  d.seed = out.seed;
  d.temperature = opt.temperature;
  d.greedy = opt.greedy;
  d.t_max = opt.t_max;
  DecodeResult r = session.decode(d);
  out.decode_ms = ms_since(t1);
  out.tokens = std::move(r.tokens);
  out.steps = static_cast<int>(out.tokens.size());
  out.hit_t_max = r.hit_t_max;
  out.chains = chains_from_tokens(out.tokens);
  for (Chain& c : out.chains)
    for (int& v : c.verts) v = to_mesh[v];
}

}  // namespace

GenerateResult generate_seams(const Model& model, const Mesh& mesh, const GenerateOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.greedy && !(opt.temperature > 0))
    throw Error(ErrorCode::kInvalidArgument, "temperature must be > 0 (or use greedy decoding)");
  if (opt.threads < 0) throw Error(ErrorCode::kInvalidArgument, "threads must be >= 0");
  if (opt.t_max < 0) throw Error(ErrorCode::kInvalidArgument, "t_max must be >= 0");
  GenerateResult res;
  std::vector<int> comp;
  const int n_comp = mesh.num_tris() ? connected_components(mesh, comp) : 0;
  res.parts.resize(n_comp);
  for (int c = 0; c < n_comp; ++c) res.parts[c].component = c;
  const int t_cap = opt.t_max > 0 ? opt.t_max : model.config().t_max;
  // More threads than cores only makes TBB warn; the result does not depend on it.
  const int cores = tbb::this_task_arena::max_concurrency();
  const int threads = opt.threads > 0 ? std::min(opt.threads, cores) : cores;
  res.stats.threads = std::min(threads, std::max(n_comp, 1));
  if (threads == 1 || n_comp <= 1) {
    Session& s = thread_session(model, t_cap);
    for (int c = 0; c < n_comp; ++c) decode_component(model, s, mesh, comp, opt, res.parts[c]);
  } else {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, n_comp, 1), [&](const tbb::blocked_range<int>& r) {
        Session& s = thread_session(model, t_cap);
        for (int c = r.begin(); c != r.end(); ++c) decode_component(model, s, mesh, comp, opt, res.parts[c]);
      });
    });
  }
  for (const PartSeams& p : res.parts) {
    ++res.stats.components;
    res.stats.steps += p.steps;
    res.stats.hit_t_max += p.hit_t_max ? 1 : 0;
    res.stats.encode_ms += p.encode_ms;
    res.stats.decode_ms += p.decode_ms;
  }
  res.stats.wall_ms = ms_since(t0);
  return res;
}

std::vector<Chain> model_seams(const Mesh& mesh, const std::string& weights_path_or_empty,
                               const GenerateOptions& options) {
  std::shared_ptr<const Model> model;
  if (weights_path_or_empty.empty()) {
    model = Model::default_model();
  } else {
    static std::mutex mu;
    static std::map<std::string, std::shared_ptr<const Model>> cache;
    std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(weights_path_or_empty);
    if (it == cache.end()) it = cache.emplace(weights_path_or_empty, Model::load(weights_path_or_empty)).first;
    model = it->second;
  }
  return generate_seams(*model, mesh, options).chains();
}

}  // namespace seamgen
