#include "seams/dataset.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace seamgen {

namespace {

double uv_area(const std::array<Vec2, 3>& uv) {
  return 0.5 * std::abs((uv[1][0] - uv[0][0]) * (uv[2][1] - uv[0][1]) - (uv[2][0] - uv[0][0]) * (uv[1][1] - uv[0][1]));
}

uint64_t hash_geometry(const std::vector<Vec3>& pos, size_t ntris) {
  std::vector<std::array<int64_t, 3>> q(pos.size());
  for (size_t i = 0; i < pos.size(); ++i)
    for (int d = 0; d < 3; ++d) q[i][d] = std::llround(pos[i][d] * 1000.0);
  std::sort(q.begin(), q.end());
  uint64_t h = 1469598103934665603ULL ^ (ntris * 0x9E3779B97F4A7C15ULL);
  for (const auto& k : q)
    for (int64_t v : k) h = (h ^ static_cast<uint64_t>(v)) * 1099511628211ULL;
  return h;
}

}  // namespace

void DatasetCounts::add(const DatasetCounts& o) {
  parts += o.parts;
  kept += o.kept;
  for (const auto& [k, v] : o.dropped) dropped[k] += v;
}

int count_uv_islands(const Mesh& m, const std::vector<int>& seams) {
  std::vector<uint8_t> cut(m.edges.size(), 0);
  for (int e : seams) cut[e] = 1;
  std::vector<int> id;
  return label_charts(m, cut, id);
}

std::vector<PartSample> dataset_parts(const Mesh& mesh, const DatasetOptions& opt, DatasetCounts& counts) {
  std::vector<PartSample> out;
  std::vector<int> comp;
  const int nc = connected_components(mesh, comp);
  std::vector<int> comp_tris(nc, 0);
  for (int c : comp) ++comp_tris[c];
  // Edges the repair had to separate (more than two faces, or faces the
  // repair detached) appear more than once by input ids. A part touching
  // such an edge is a non-manifold leftover. (A part split off at a bow-tie
  // vertex is manifold and stays.)
  std::map<std::pair<int, int>, int> by_input;
  auto input_pair = [&](const Mesh& m, int e) {
    const int a = m.vertex_input[m.edges[e][0]], b = m.vertex_input[m.edges[e][1]];
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  for (int e = 0; e < static_cast<int>(mesh.edges.size()); ++e) ++by_input[input_pair(mesh, e)];
  auto drop = [&](const char* why) { ++counts.dropped[why]; };
  for (int c = 0; c < nc; ++c) {
    ++counts.parts;
    if (comp_tris[c] < opt.min_triangles) { drop("too_small"); continue; }
    if (comp_tris[c] > opt.max_triangles) { drop("too_large"); continue; }
    std::vector<int> parent;
    PartSample s;
    s.part = extract_component(mesh, comp, c, &parent);
    const Mesh& p = s.part;
    bool separated = false;
    for (int e = 0; e < static_cast<int>(p.edges.size()) && !separated; ++e)
      separated = by_input[input_pair(p, e)] > 1;
    if (separated) {
      drop("nonmanifold");
      continue;
    }
    if (!std::all_of(p.tri_has_uv.begin(), p.tri_has_uv.end(), [](uint8_t x) { return x != 0; })) {
      drop("missing_uv");
      continue;
    }
    const std::vector<int> seams = seam_edges_from_uv(p);
    if (seams.empty()) {
      const bool closed = std::none_of(p.edge_tris.begin(), p.edge_tris.end(), [](const auto& et) { return et[1] < 0; });
      drop(closed ? "closed_no_seam" : "open_no_seam");
      continue;
    }
    // Layouts that are not cuts: palettes, leftovers, scattered density.
    const int nt = static_cast<int>(p.num_tris());
    std::vector<double> a3(nt), auv(nt);
    double total_uv = 0, total_3d = 0;
    for (int t = 0; t < nt; ++t) {
      a3[t] = triangle_area(p, t);
      auv[t] = uv_area(p.tri_uv[t]);
      total_uv += auv[t];
      total_3d += a3[t];
    }
    if (total_uv <= opt.min_uv_area) { drop("uv_area_tiny"); continue; }
    const double tiny = 1e-6 * total_uv / nt;
    const int zero = static_cast<int>(std::count_if(auv.begin(), auv.end(), [&](double x) { return x <= tiny; }));
    if (zero > opt.max_zero_uv_share * nt) { drop("zero_area_uv_faces"); continue; }
    s.n_islands = count_uv_islands(p, seams);
    if (s.n_islands > opt.max_islands_per_triangle * nt) { drop("too_many_islands"); continue; }
    {
      std::vector<std::pair<double, double>> dens;  // (density, 3D area)
      for (int t = 0; t < nt; ++t)
        if (a3[t] > 0) dens.push_back({std::sqrt(auv[t] / a3[t]), a3[t]});
      std::sort(dens.begin(), dens.end());
      double acc = 0, typical = 0;
      for (const auto& [d, a] : dens)
        if ((acc += a) >= 0.5 * total_3d) { typical = d; break; }
      double within = 0;
      for (const auto& [d, a] : dens)
        if (d >= typical / opt.density_factor && d <= typical * opt.density_factor) within += a;
      if (typical <= 0 || within < opt.min_density_share * total_3d) { drop("density_spread"); continue; }
    }
    const std::vector<Chain> chains = chaining_seams(p, seams);
    s.tokens = tokens_from_chains(chains);
    if (s.tokens.size() > opt.max_tokens) { drop("too_long"); continue; }
    if (!validate_tokens(p, s.tokens).empty()) { drop("invalid_walk"); continue; }
    s.n_chains = static_cast<int>(chains.size());
    s.n_loops = static_cast<int>(std::count_if(chains.begin(), chains.end(), [](const Chain& ch) { return ch.loop; }));
    s.n_seam_edges = static_cast<int>(seams.size());
    // Normalise: centre on the box, longest side to [-1, 1].
    Vec3 lo = p.positions[0], hi = p.positions[0];
    for (const auto& q : p.positions)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], q[d]);
        hi[d] = std::max(hi[d], q[d]);
      }
    const double half = 0.5 * std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    s.positions.resize(p.num_vertices());
    for (size_t v = 0; v < p.num_vertices(); ++v)
      for (int d = 0; d < 3; ++d) s.positions[v][d] = (p.positions[v][d] - 0.5 * (lo[d] + hi[d])) / half;
    s.normals = vertex_normals(p);
    s.geometry_hash = hash_geometry(s.positions, p.num_tris());
    ++counts.kept;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace seamgen
