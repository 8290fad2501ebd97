// generate_seams: per-component features, encode and decode, in parallel
// over components and patches on std::threads (one Session per thread,
// reused within a call; the calling thread's across calls). Divided parts:
// divide.cc.
#include "model/generate.h"

#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <chrono>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "base/error.h"

namespace seamgen {

uint64_t component_seed(uint64_t seed, int component) {
  return seed + static_cast<uint64_t>(component) * 0x9E3779B97F4A7C15ULL;
}

uint64_t candidate_seed(uint64_t part_seed, int j) {
  return part_seed + static_cast<uint64_t>(j) * 0xBF58476D1CE4E5B9ULL;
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
Session& thread_session(const Model& model, int t_cap, int lanes) {
  struct Cached {
    uint64_t model_id = 0;
    std::unique_ptr<Session> session;
  };
  thread_local Cached cached;
  if (!cached.session || cached.model_id != model.instance_id() || cached.session->t_capacity() < t_cap ||
      cached.session->lanes() < lanes) {
    cached.session.reset();
    cached.session = std::make_unique<Session>(model, t_cap, lanes);
    cached.model_id = model.instance_id();
  }
  return *cached.session;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Patch p of a divided part as a mesh of its own: a vertex where the patch
// touches itself only at that vertex gets one copy per fan, so the patch is
// manifold. to_part receives the part vertex of every patch vertex.
Mesh patch_mesh(const Mesh& part, const std::vector<int>& patch_of_tri, int p, std::vector<int>& to_part) {
  const int F = static_cast<int>(part.num_tris());
  std::vector<int> tris;
  for (int t = 0; t < F; ++t)
    if (patch_of_tri[t] == p) tris.push_back(t);
  std::vector<int> local(F, -1);
  for (size_t i = 0; i < tris.size(); ++i) local[tris[i]] = static_cast<int>(i);
  // Wedges: corners joined across the patch's interior edges.
  std::vector<int> parent(3 * tris.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto corner = [&](int t, int v) {
    for (int k = 0; k < 3; ++k)
      if (part.tris[t][k] == v) return k;
    return 0;
  };
  for (size_t i = 0; i < tris.size(); ++i) {
    const int t = tris[i];
    for (int k = 0; k < 3; ++k) {
      const int e = part.tri_edges[t][k];
      const int g = part.edge_tris[e][0] == t ? part.edge_tris[e][1] : part.edge_tris[e][0];
      if (g < 0 || local[g] < 0) continue;
      for (int v : {part.edges[e][0], part.edges[e][1]}) {
        int a = find(3 * static_cast<int>(i) + corner(t, v)), b = find(3 * local[g] + corner(g, v));
        if (a > b) std::swap(a, b);
        if (a != b) parent[b] = a;
      }
    }
  }
  Mesh out;
  std::vector<int> id(parent.size(), -1);
  to_part.clear();
  for (size_t i = 0; i < tris.size(); ++i) {
    const int t = tris[i];
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const int r = find(3 * static_cast<int>(i) + k);
      if (id[r] < 0) {
        const int v = part.tris[t][k];
        id[r] = static_cast<int>(out.positions.size());
        out.positions.push_back(part.positions[v]);
        out.vertex_input.push_back(part.vertex_input[v]);
        to_part.push_back(v);
      }
      tri[k] = id[r];
    }
    out.tris.push_back(tri);
    out.tri_input_face.push_back(part.tri_input_face[t]);
    if (!part.tri_input_corner.empty()) out.tri_input_corner.push_back(part.tri_input_corner[t]);
    out.tri_uv.push_back(part.tri_uv[t]);
    out.tri_has_uv.push_back(part.tri_has_uv[t]);
  }
  build_connectivity(out);
  return out;
}

// What one connected component needs across the stages.
struct Component {
  Mesh part;
  std::vector<int> to_mesh;       // part vertex -> Mesh vertex
  std::vector<int> patch_of_tri;  // divided parts only
  std::vector<Mesh> patches;
  std::vector<std::vector<int>> patch_to_part;
  std::vector<std::vector<Chain>> patch_chains;  // part vertex ids
};

struct DecodeOut {
  std::vector<int> tokens;
  int steps = 0;
  int64_t decode_rows = 0;  // Session::decode_rows
  bool hit_t_max = false;
  double encode_ms = 0, decode_ms = 0, score_ms = 0;
  std::vector<PartSeams::Candidate> candidates;  // best of K only
  int chosen = 0;
};

// Sum of ranks over the criteria (lower is better in each; tied values
// share their mean rank), per candidate.
std::vector<double> rank_sums(const std::vector<std::vector<double>>& crit) {
  const size_t K = crit.size();
  std::vector<double> sum(K, 0.0);
  if (K == 0) return sum;
  size_t n_crit = crit[0].size();
  for (const auto& c : crit) n_crit = std::min(n_crit, c.size());
  for (size_t q = 0; q < n_crit; ++q)
    for (size_t j = 0; j < K; ++j) {
      double less = 0, equal = 0;
      for (size_t i = 0; i < K; ++i) {
        // NaN counts as worse than any number
        const double a = crit[i][q], b = crit[j][q];
        if (std::isnan(a) && std::isnan(b)) equal += 1;
        else if (std::isnan(b) || a < b) less += 1;
        else if (!std::isnan(a) && a == b) equal += 1;
      }
      sum[j] += less + (equal + 1) / 2;  // 1-based mean rank
    }
  return sum;
}

// The longest token sequence the decoder's masks allow on a part: every
// step takes an undirected edge not taken before, every chain has a step,
// and each chain adds a start and a separator (then one [EOS]), so at most
// 3 E + 1 tokens for E edges. A Session needs no more KV cache than that
// (nor than t_max): a small part no longer allocates and clears a cache of
// t_max positions.
int sequence_bound(const Mesh& part, int t_max) {
  const int64_t bound = 3 * static_cast<int64_t>(part.edges.size()) + 2;
  return static_cast<int>(std::min<int64_t>(t_max, bound));
}

// The user's constraints on one decoded unit (a part or a patch), in its own
// vertex ids: the kept seams as a forced token prefix (ChainingSeams chains
// joined by [EOC], as in training data; the model then decides, as after
// any chain, whether to go on, start another chain or stop) and the
// forbidden edges as vertex pairs.
struct UnitConstraints {
  std::vector<int> prefix;
  std::vector<std::array<int, 2>> forbidden;
};

// flag: per Mesh edge, 1 = kept, 2 = forbidden; to_mesh: unit vertex -> Mesh
// vertex. Only the unit's interior edges are kept (its boundary can be no seam).
UnitConstraints unit_constraints(const Mesh& unit, const Mesh& mesh, const std::vector<int>& to_mesh,
                                 const std::vector<uint8_t>& flag) {
  UnitConstraints u;
  if (flag.empty()) return u;
  std::vector<int> keep;
  for (size_t e = 0; e < unit.edges.size(); ++e) {
    const int g = mesh.find_edge(to_mesh[unit.edges[e][0]], to_mesh[unit.edges[e][1]]);
    if (g < 0 || !flag[g]) continue;
    if (flag[g] == 2) u.forbidden.push_back({unit.edges[e][0], unit.edges[e][1]});
    else if (unit.edge_tris[e][1] >= 0) keep.push_back(static_cast<int>(e));
  }
  if (!keep.empty()) {
    u.prefix = tokens_from_chains(chaining_seams(unit, keep));
    u.prefix.pop_back();  // no [EOS]: the model goes on after the last kept chain's last vertex
  }
  return u;
}

bool has_interior_edge(const Mesh& m) {
  for (const auto& et : m.edge_tris)
    if (et[1] >= 0) return true;
  return false;
}

// t_max: sequence_bound(part, ...), which the session holds. K: sequences
// decoded (best of K when K > 1, scored by opt.score; the session has K lanes).
DecodeOut decode_part(const Model& model, Session& session, const Mesh& part, uint64_t seed,
                      const GenerateOptions& opt, int K, int t_max, const UnitConstraints& uc) {
  DecodeOut out;
  if (!uc.prefix.empty() && uc.prefix.size() + 1 >= static_cast<size_t>(t_max)) {
    // The kept seams fill the token budget: they are the part's seams.
    out.tokens = uc.prefix;
    out.tokens.push_back(kEOS);
    out.steps = static_cast<int>(out.tokens.size());
    out.hit_t_max = true;
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const PartFeatures f = part_features(part, model.config().n_points, seed);
  session.encode(f.input());
  out.encode_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  DecodeOptions d;
  d.temperature = opt.temperature;
  d.greedy = opt.greedy;
  d.t_max = t_max;
  d.forced_prefix = uc.prefix;
  d.forbidden = uc.forbidden;
  std::vector<DecodeOptions> lanes(K, d);
  for (int j = 0; j < K; ++j) lanes[j].seed = candidate_seed(seed, j);  // candidate 0: `seed` itself
  std::vector<DecodeResult> rs = session.decode_lanes(lanes);
  out.decode_ms = ms_since(t1);
  out.decode_rows = session.decode_rows();
  if (K > 1) {
    const auto t2 = std::chrono::steady_clock::now();
    std::vector<std::vector<double>> crit(K);
    out.candidates.resize(K);
    for (int j = 0; j < K; ++j) {
      PartSeams::Candidate& c = out.candidates[j];
      c.seed = lanes[j].seed;
      c.steps = static_cast<int>(rs[j].tokens.size());
      c.hit_t_max = rs[j].hit_t_max;
      // Samples that agree (often, at a low temperature) are scored once.
      int same = 0;
      while (same < j && rs[same].tokens != rs[j].tokens) ++same;
      if (same < j) {
        c.seam_edges = out.candidates[same].seam_edges;
        crit[j] = crit[same];
      } else {
        const std::vector<Chain> chains = chains_from_tokens(rs[j].tokens);
        c.seam_edges = static_cast<int>(chain_edges(part, chains).size());
        crit[j] = opt.score(part, chains);
      }
      c.criteria = crit[j];
    }
    const std::vector<double> ranks = rank_sums(crit);
    for (int j = 0; j < K; ++j) {
      out.candidates[j].rank_sum = ranks[j];
      if (ranks[j] < ranks[out.chosen]) out.chosen = j;
    }
    out.score_ms = ms_since(t2);
  }
  out.tokens = std::move(rs[out.chosen].tokens);
  out.steps = static_cast<int>(out.tokens.size());
  out.hit_t_max = rs[out.chosen].hit_t_max;
  return out;
}

// The cores this process may run on (its affinity mask, as a container or
// `taskset` sets it), at least 1.
int usable_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs fn(i) for i in [0, n) on `threads` threads, the calling one among
// them (serially when 1): each takes the next index until none is left. The
// first exception stops the others taking more and is rethrown here.
template <class Fn>
void for_each_index(int n, int threads, Fn&& fn) {
  if (threads <= 1 || n <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (int i; !failed.load(std::memory_order_relaxed) && (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> helpers;
  const int extra = std::min(threads, n) - 1;
  helpers.reserve(extra);
  for (int t = 0; t < extra; ++t) helpers.emplace_back(work);
  work();
  for (std::thread& t : helpers) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

GenerateResult generate_seams(const Model& model, const Mesh& mesh, const GenerateOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.greedy && !(opt.temperature > 0))
    throw Error(ErrorCode::kInvalidArgument, "temperature must be > 0 (or use greedy decoding)");
  if (opt.threads < 0) throw Error(ErrorCode::kInvalidArgument, "threads must be >= 0");
  if (opt.t_max < 0) throw Error(ErrorCode::kInvalidArgument, "t_max must be >= 0");
  if (opt.max_patch_tris < 0) throw Error(ErrorCode::kInvalidArgument, "max_patch_tris must be >= 0");
  if (opt.candidates < 1 || opt.candidates > kMaxCandidates)
    throw Error(ErrorCode::kInvalidArgument, "candidates must be in 1.." + std::to_string(kMaxCandidates));
  if (opt.candidates > 1 && opt.greedy)
    throw Error(ErrorCode::kInvalidArgument, "candidates > 1 needs sampling (greedy decoding gives one sequence)");
  if (opt.candidates > 1 && !opt.score)
    throw Error(ErrorCode::kInvalidArgument, "candidates > 1 needs a score");
  if (std::isnan(opt.max_chart_curvature)) throw Error(ErrorCode::kInvalidArgument, "max_chart_curvature is NaN");
  // The constraints, one flag per Mesh edge (none: empty).
  std::vector<uint8_t> flag;
  if (!opt.keep_edges.empty() || !opt.forbid_edges.empty()) {
    flag.assign(mesh.edges.size(), 0);
    auto set = [&](const std::vector<int>& ids, uint8_t f, const char* what) {
      for (int e : ids) {
        if (e < 0 || static_cast<size_t>(e) >= mesh.edges.size())
          throw Error(ErrorCode::kInvalidArgument, std::string(what) + " edge id " + std::to_string(e) + " out of range");
        if (flag[e] && flag[e] != f)
          throw Error(ErrorCode::kInvalidArgument, "edge " + std::to_string(e) + " is both kept and forbidden");
        flag[e] = f;
      }
    };
    set(opt.keep_edges, 1, "kept");
    set(opt.forbid_edges, 2, "forbidden");
  }
  GenerateResult res;
  std::vector<int> comp;
  const int n_comp = mesh.num_tris() ? connected_components(mesh, comp) : 0;
  res.parts.resize(n_comp);
  for (int c = 0; c < n_comp; ++c) res.parts[c].component = c;
  const int t_cap = opt.t_max > 0 ? opt.t_max : model.config().t_max;
  // More threads than cores would only compete; the result does not depend on it.
  const int cores = usable_cores();
  const int threads = opt.threads > 0 ? std::min(opt.threads, cores) : cores;

  // 1. Extract every part; divide the ones above the patch limit.
  std::vector<Component> comps(n_comp);
  for_each_index(n_comp, threads, [&](int c) {
    Component& k = comps[c];
    PartSeams& out = res.parts[c];
    k.part = extract_component(mesh, comp, c, &k.to_mesh);
    out.n_vertices = static_cast<int>(k.part.num_vertices());
    out.n_tris = static_cast<int>(k.part.num_tris());
    out.seed = component_seed(opt.seed, c);
    if (opt.max_patch_tris > 0 && out.n_tris > opt.max_patch_tris) {
      const auto td = std::chrono::steady_clock::now();
      int n_patches = 0;
      k.patch_of_tri = divide_part(k.part, opt.max_patch_tris, &n_patches);
      k.patches.resize(n_patches);
      k.patch_to_part.resize(n_patches);
      k.patch_chains.resize(n_patches);
      out.patches.resize(n_patches);
      for (int p = 0; p < n_patches; ++p) {
        k.patches[p] = patch_mesh(k.part, k.patch_of_tri, p, k.patch_to_part[p]);
        out.patches[p].n_vertices = static_cast<int>(k.patches[p].num_vertices());
        out.patches[p].n_tris = static_cast<int>(k.patches[p].num_tris());
        out.patches[p].seed = patch_seed(out.seed, p);
      }
      out.divide_ms = ms_since(td);
    }
  });

  // 2. Decode every whole part and every patch: independent units.
  std::vector<std::pair<int, int>> units;  // (component, patch or -1)
  for (int c = 0; c < n_comp; ++c) {
    if (comps[c].patches.empty()) units.push_back({c, -1});
    for (int p = 0; p < static_cast<int>(comps[c].patches.size()); ++p) units.push_back({c, p});
  }
  std::vector<DecodeOut> decoded(units.size());
  std::mutex progress_mu;
  std::atomic<bool> cancelled{false};
  int64_t tris_done = 0;
  const double tris_total = static_cast<double>(std::max<size_t>(mesh.num_tris(), 1));
  for_each_index(static_cast<int>(units.size()), threads, [&](int u) {
    if (cancelled.load()) return;
    const auto [c, p] = units[u];
    const Mesh& unit = p < 0 ? comps[c].part : comps[c].patches[p];
    // A unit without an interior edge (a lone triangle, a strip meeting only
    // at corners) has nothing to cut: the model is not run on it.
    if (has_interior_edge(unit)) {
      const int t_max = sequence_bound(unit, t_cap);
      const int K = p < 0 ? opt.candidates : 1;  // a patch decodes one sequence
      Session& s = thread_session(model, t_max, K);
      std::vector<int> to_mesh;
      if (!flag.empty()) {
        if (p < 0) {
          to_mesh = comps[c].to_mesh;
        } else {
          to_mesh.resize(unit.num_vertices());
          for (size_t v = 0; v < to_mesh.size(); ++v) to_mesh[v] = comps[c].to_mesh[comps[c].patch_to_part[p][v]];
        }
      }
      const UnitConstraints uc = unit_constraints(unit, mesh, to_mesh, flag);
      decoded[u] = decode_part(model, s, unit, p < 0 ? res.parts[c].seed : res.parts[c].patches[p].seed, opt, K,
                               t_max, uc);
    }
    if (opt.progress) {
      std::lock_guard<std::mutex> lock(progress_mu);
      tris_done += static_cast<int64_t>(unit.num_tris());
      bool go = false;
      try {
        go = opt.progress(static_cast<double>(tris_done) / tris_total);
      } catch (...) {
        go = false;  // a throwing callback cancels
      }
      if (!go) cancelled.store(true);
    }
    if (p < 0) return;
    std::vector<Chain> ch = chains_from_tokens(decoded[u].tokens);
    for (Chain& x : ch)
      for (int& v : x.verts) v = comps[c].patch_to_part[p][v];
    comps[c].patch_chains[p] = std::move(ch);
  });
  for (size_t u = 0; u < units.size(); ++u) {
    const auto [c, p] = units[u];
    PartSeams& out = res.parts[c];
    DecodeOut& d = decoded[u];
    out.steps += d.steps;
    out.decode_rows += d.decode_rows;
    out.hit_t_max = out.hit_t_max || d.hit_t_max;
    out.encode_ms += d.encode_ms;
    out.decode_ms += d.decode_ms;
    out.score_ms += d.score_ms;
    if (p < 0) {
      out.candidates = std::move(d.candidates);
      out.chosen = d.chosen;
      out.tokens = std::move(d.tokens);
      out.chains = chains_from_tokens(out.tokens);
      for (Chain& ch : out.chains)
        for (int& v : ch.verts) v = comps[c].to_mesh[v];
    } else {
      out.patches[p].steps = d.steps;
      out.patches[p].hit_t_max = d.hit_t_max;
    }
  }

  if (cancelled.load()) {
    res.cancelled = true;
    res.stats.wall_ms = ms_since(t0);
    return res;
  }

  // 3. Divided parts: the patches' seams plus the patch boundaries still needed.
  for_each_index(n_comp, threads, [&](int c) {
    Component& k = comps[c];
    if (k.patches.empty()) return;
    PartSeams& out = res.parts[c];
    const auto tm = std::chrono::steady_clock::now();
    std::vector<int> model_edges;
    for (size_t p = 0; p < k.patch_chains.size(); ++p) {
      const std::vector<int> e = chain_edges(k.part, k.patch_chains[p]);
      out.patches[p].seam_edges = static_cast<int>(e.size());
      model_edges.insert(model_edges.end(), e.begin(), e.end());
    }
    if (!flag.empty())  // kept seams on the patch boundaries stay seams, as the model's do
      for (size_t e = 0; e < k.part.edges.size(); ++e) {
        const int g = mesh.find_edge(k.to_mesh[k.part.edges[e][0]], k.to_mesh[k.part.edges[e][1]]);
        if (g >= 0 && flag[g] == 1 && k.part.edge_tris[e][1] >= 0) model_edges.push_back(static_cast<int>(e));
      }
    std::sort(model_edges.begin(), model_edges.end());
    model_edges.erase(std::unique(model_edges.begin(), model_edges.end()), model_edges.end());
    const std::vector<int> seams = merge_patch_seams(k.part, k.patch_of_tri, model_edges, opt.max_chart_curvature);
    for (size_t e = 0; e < k.part.edges.size(); ++e) {
      const auto& et = k.part.edge_tris[e];
      if (et[1] >= 0 && k.patch_of_tri[et[0]] != k.patch_of_tri[et[1]]) {
        ++out.patch_boundary_edges;
        if (!std::binary_search(model_edges.begin(), model_edges.end(), static_cast<int>(e)) &&
            std::binary_search(seams.begin(), seams.end(), static_cast<int>(e)))
          ++out.kept_boundary_edges;
      }
    }
    out.chains = trace_chains(k.part, seams);
    for (Chain& ch : out.chains)
      for (int& v : ch.verts) v = k.to_mesh[v];
    out.merge_ms = ms_since(tm);
  });

  res.stats.threads = std::min(threads, std::max(static_cast<int>(units.size()), 1));
  for (const PartSeams& p : res.parts) {
    ++res.stats.components;
    res.stats.divided += p.patches.empty() ? 0 : 1;
    res.stats.patches += static_cast<int>(p.patches.size());
    res.stats.steps += p.steps;
    res.stats.decode_rows += p.decode_rows;
    res.stats.hit_t_max += p.hit_t_max ? 1 : 0;
    res.stats.encode_ms += p.encode_ms;
    res.stats.decode_ms += p.decode_ms;
    res.stats.score_ms += p.score_ms;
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
