// Divide-and-conquer decoding of parts far above the training size
// (generate.h): divide_part cuts a part into patches the model can decode,
// merge_patch_seams decides which patch boundaries stay seams.
//
// Why plane cuts and not the paper's scheme as written: MeshTailor §4.5
// decodes a seam loop on the dense mesh itself and recurses into the pieces
// it separates, which needs one full decoding pass on the dense mesh first —
// the pass that is too long and too far outside the training size here. So
// the division is geometric: the largest patch is cut by the cheapest
// balanced plane cut across a principal axis (the narrowest waist of a limb,
// preferring sharp edges), the way the paper's canonical order cuts the
// largest patch by its most balanced loop; each patch is then decoded as a
// part of its own, and the dividing cuts are seams, as the paper's dividing
// loops are, unless merge_patch_seams finds them unnecessary.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <array>
#include <functional>
#include <limits>
#include <numeric>
#include <tuple>

#include "base/error.h"
#include "model/generate.h"
#include "mesh/chart_topology.h"
#include "mesh/union_find.h"
#include "mesh/vec3.h"

namespace seamgen {

using detail::cross;
using detail::dot;
using detail::norm;
using detail::sub;

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 centroid(const Mesh& m, int t) {
  const auto& T = m.tris[t];
  Vec3 c{0, 0, 0};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) c[i] += m.positions[T[k]][i] / 3;
  return c;
}

double edge_length(const Mesh& m, int e) {
  return norm(sub(m.positions[m.edges[e][0]], m.positions[m.edges[e][1]]));
}

// Cost of cutting along edge e: its length, down to a fifth for an edge
// whose dihedral angle is 90 degrees or more.
double cut_weight(const Mesh& m, int e) {
  const double len = edge_length(m, e);
  const int a = m.edge_tris[e][0], b = m.edge_tris[e][1];
  if (a < 0 || b < 0) return len;
  const double c = std::clamp(dot(triangle_normal(m, a), triangle_normal(m, b)), -1.0, 1.0);
  const double sharp = std::min(1.0, std::acos(c) / (kPi / 2));
  return len * (1.0 - 0.8 * sharp);
}

class Divider {
 public:
  Divider(const Mesh& m, int max_tris) : m_(m), max_(max_tris), local_(m.num_tris(), -1), side_(m.num_tris(), 0) {
    const int F = static_cast<int>(m.num_tris());
    cen_.resize(F);
    area_.resize(F);
    for (int t = 0; t < F; ++t) {
      cen_[t] = centroid(m, t);
      area_[t] = triangle_area(m, t);
    }
    w_.resize(m.edges.size());
    for (size_t e = 0; e < m.edges.size(); ++e) w_[e] = cut_weight(m, static_cast<int>(e));
    patch_.assign(F, -1);
  }

  // Splits `faces` (edge-connected) until every piece fits, depth-first.
  void split(std::vector<int> faces) {
    const int n = static_cast<int>(faces.size());
    if (n <= max_) {
      for (int t : faces) patch_[t] = n_patches_;
      ++n_patches_;
      return;
    }
    for (int i = 0; i < n; ++i) local_[faces[i]] = i;
    const std::vector<Vec3> axes = principal_axes(faces);
    const int lo = std::max(1, static_cast<int>(std::floor(0.3 * n)));
    const int hi = std::min(n - 1, static_cast<int>(std::ceil(0.7 * n)));
    double best = std::numeric_limits<double>::infinity();
    int best_k = -1, best_axis = 0;
    std::vector<int> order(n), rank(n);
    std::vector<double> proj(n);
    auto sort_along = [&](const Vec3& ax) {
      for (int i = 0; i < n; ++i) proj[i] = dot(cen_[faces[i]], ax);
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        return proj[a] != proj[b] ? proj[a] < proj[b] : faces[a] < faces[b];
      });
    };
    for (size_t ai = 0; ai < axes.size(); ++ai) {
      sort_along(axes[ai]);
      for (int i = 0; i < n; ++i) rank[order[i]] = i;
      double cost = 0;
      for (int i = 0; i < n; ++i) {
        const int t = faces[order[i]];
        for (int k = 0; k < 3; ++k) {
          const int e = m_.tri_edges[t][k];
          const int g = m_.other_tri(e, t);
          if (g < 0 || local_[g] < 0) continue;
          cost += rank[local_[g]] < i ? -w_[e] : w_[e];
        }
        const int kk = i + 1;
        if (kk < lo || kk > hi) continue;
        const double score = cost * (1.0 + 0.25 * std::abs(2.0 * kk / n - 1.0));
        if (score < best) {
          best = score;
          best_k = kk;
          best_axis = static_cast<int>(ai);
        }
      }
    }
    sort_along(axes[best_axis]);
    for (int i = 0; i < n; ++i) side_[faces[order[i]]] = i < best_k ? 0 : 1;
    // Slivers: a piece of one side that is not that side's largest and holds
    // under 5% of the triangles goes to the other side.
    auto pieces = components(faces);
    std::array<int, 2> largest{-1, -1};
    for (int p = 0; p < static_cast<int>(pieces.size()); ++p) {
      const int s = side_[pieces[p][0]];
      if (largest[s] < 0 || pieces[p].size() > pieces[largest[s]].size()) largest[s] = p;
    }
    bool flipped = false;
    for (int p = 0; p < static_cast<int>(pieces.size()); ++p) {
      const int s = side_[pieces[p][0]];
      if (p != largest[s] && pieces[p].size() * 20 < static_cast<size_t>(n)) {
        for (int t : pieces[p]) side_[t] = 1 - s;
        flipped = true;
      }
    }
    if (flipped) pieces = components(faces);
    for (int t : faces) local_[t] = -1;
    // Lower side first; within a side, pieces in order of their first
    // triangle in `faces` (components() order).
    std::vector<int> idx(pieces.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(),
                     [&](int a, int b) { return side_[pieces[a][0]] < side_[pieces[b][0]]; });
    for (int p : idx) split(std::move(pieces[p]));
  }

  std::vector<int> take(int* n_patches) {
    *n_patches = n_patches_;
    return std::move(patch_);
  }

 private:
  // Principal axes of the area-weighted centroids, largest spread first.
  std::vector<Vec3> principal_axes(const std::vector<int>& faces) const {
    double wsum = 0;
    Vec3 mean{0, 0, 0};
    for (int t : faces) wsum += area_[t];
    const bool uniform = !(wsum > 0);
    if (uniform) wsum = static_cast<double>(faces.size());
    for (int t : faces)
      for (int i = 0; i < 3; ++i) mean[i] += (uniform ? 1.0 : area_[t]) * cen_[t][i] / wsum;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int t : faces) {
      const double w = (uniform ? 1.0 : area_[t]) / wsum;
      const Vec3 d = sub(cen_[t], mean);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) C(i, j) += w * d[i] * d[j];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    std::vector<Vec3> axes;
    for (int c = 2; c >= 0; --c) {
      const Eigen::Vector3d v = es.eigenvectors().col(c);
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      axes.push_back({v[0], v[1], v[2]});
    }
    if (axes.empty()) axes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    return axes;
  }

  // Edge-connected pieces of `faces` (local_ set) joined only within a side,
  // in order of their first triangle in `faces`.
  std::vector<std::vector<int>> components(const std::vector<int>& faces) {
    std::vector<std::vector<int>> out;
    std::vector<char> seen(faces.size(), 0);
    std::vector<int> stack;
    for (size_t i = 0; i < faces.size(); ++i) {
      if (seen[i]) continue;
      std::vector<int> piece;
      seen[i] = 1;
      stack.push_back(faces[i]);
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        piece.push_back(t);
        for (int k = 0; k < 3; ++k) {
          const int g = m_.other_tri(m_.tri_edges[t][k], t);
          if (g < 0 || local_[g] < 0 || seen[local_[g]] || side_[g] != side_[t]) continue;
          seen[local_[g]] = 1;
          stack.push_back(g);
        }
      }
      out.push_back(std::move(piece));
    }
    return out;
  }

  const Mesh& m_;
  const int max_;
  std::vector<Vec3> cen_;
  std::vector<double> area_, w_;
  std::vector<int> local_;   // index in the faces being split, -1 outside
  std::vector<int> side_;
  std::vector<int> patch_;
  int n_patches_ = 0;
};

}  // namespace

uint64_t patch_seed(uint64_t component_seed, int patch) {
  return component_seed + static_cast<uint64_t>(patch + 1) * 0xD1B54A32D192ED03ULL;
}

std::vector<int> divide_part(const Mesh& part, int max_tris, int* n_patches) {
  const int F = static_cast<int>(part.num_tris());
  if (part.tri_edges.size() != part.tris.size()) throw Error(ErrorCode::kInternal, "divide_part: mesh has no connectivity");
  if (max_tris <= 0 || F <= max_tris) {
    *n_patches = F ? 1 : 0;
    return std::vector<int>(F, 0);
  }
  Divider d(part, max_tris);
  std::vector<int> all(F);
  std::iota(all.begin(), all.end(), 0);
  // A part that is not edge-connected is divided piece by piece.
  std::vector<int> comp;
  const int n_comp = connected_components(part, comp);
  if (n_comp <= 1) {
    d.split(std::move(all));
  } else {
    std::vector<std::vector<int>> pieces(n_comp);
    for (int t = 0; t < F; ++t) pieces[comp[t]].push_back(t);
    for (auto& p : pieces) d.split(std::move(p));
  }
  return d.take(n_patches);
}

std::vector<int> merge_patch_seams(const Mesh& m, const std::vector<int>& patch_of_tri,
                                   const std::vector<int>& model_seams, double max_curvature) {
  const int F = static_cast<int>(m.num_tris());
  const int E = static_cast<int>(m.edges.size());
  if (static_cast<int>(patch_of_tri.size()) != F)
    throw Error(ErrorCode::kInvalidArgument, "merge_patch_seams: one patch id per triangle expected");
  // 0: joined, 1: model seam, 2: patch boundary (removable)
  std::vector<char> cut(E, 0);
  for (int e : model_seams) {
    if (e < 0 || e >= E) throw Error(ErrorCode::kInvalidArgument, "merge_patch_seams: seam edge out of range");
    cut[e] = 1;
  }
  for (int e = 0; e < E; ++e) {
    const auto& et = m.edge_tris[e];
    if (!cut[e] && et[1] >= 0 && patch_of_tri[et[0]] != patch_of_tri[et[1]]) cut[e] = 2;
  }
  auto result = [&] {
    std::vector<int> out;
    for (int e = 0; e < E; ++e)
      if (cut[e] && !m.is_boundary_edge(e)) out.push_back(e);
    return out;
  };
  if (max_curvature < 0) return result();

  // Runs of a boundary are not continued through a vertex on a model seam,
  // so a boundary can be joined on one side of a seam's end and kept on the other.
  std::vector<char> on_seam(m.num_vertices(), 0);
  for (int e = 0; e < E; ++e)
    if (cut[e] == 1) on_seam[m.edges[e][0]] = on_seam[m.edges[e][1]] = 1;
  ChartTopology topo(m);
  // Initial charts: triangles joined across uncut edges.
  std::vector<int> label(F, -1);
  std::vector<std::vector<int>> faces;
  {
    std::vector<int> stack;
    for (int s = 0; s < F; ++s) {
      if (label[s] >= 0) continue;
      const int c = static_cast<int>(faces.size());
      faces.emplace_back();
      label[s] = c;
      stack.push_back(s);
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        faces[c].push_back(t);
        for (int k = 0; k < 3; ++k) {
          const int e = m.tri_edges[t][k];
          const int g = m.other_tri(e, t);
          if (g < 0 || cut[e] || label[g] >= 0) continue;
          label[g] = c;
          stack.push_back(g);
        }
      }
    }
  }
  auto joined_now = [&](int e) { return cut[e] == 0 && !m.is_boundary_edge(e); };
  const int C0 = static_cast<int>(faces.size());
  std::vector<int> chi(C0);
  std::vector<double> curv(C0);
  for (int c = 0; c < C0; ++c) std::tie(chi[c], curv[c]) = topo.eval(faces[c], joined_now);
  faces.clear();
  UnionFind charts;
  charts.parent.resize(C0);
  std::iota(charts.parent.begin(), charts.parent.end(), 0);
  auto chart_of = [&](int t) { return charts.find(label[t]); };

  // Triangles around each vertex (CSR) for the local join tests.
  std::vector<int> vt_off(m.num_vertices() + 1, 0), vt;
  for (const auto& T : m.tris)
    for (int v : T) ++vt_off[v + 1];
  for (size_t v = 0; v < m.num_vertices(); ++v) vt_off[v + 1] += vt_off[v];
  vt.resize(vt_off.back());
  {
    std::vector<int> fill(vt_off.begin(), vt_off.end() - 1);
    for (int t = 0; t < F; ++t)
      for (int v : m.tris[t]) vt[fill[v]++] = t;
  }
  std::vector<char> vboundary(m.num_vertices(), 0);
  for (int e = 0; e < E; ++e)
    if (m.is_boundary_edge(e)) vboundary[m.edges[e][0]] = vboundary[m.edges[e][1]] = 1;
  std::vector<double> abs_deficit(m.num_vertices(), 0);
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    double sum = 0;
    for (int i = vt_off[v]; i < vt_off[v + 1]; ++i) {
      const auto& T = m.tris[vt[i]];
      const int k = m.corner_of(vt[i], static_cast<int>(v));
      const Vec3 x = sub(m.positions[T[(k + 1) % 3]], m.positions[T[k]]);
      const Vec3 y = sub(m.positions[T[(k + 2) % 3]], m.positions[T[k]]);
      const double nx = norm(x), ny = norm(y);
      sum += nx > 0 && ny > 0 ? std::acos(std::clamp(dot(x, y) / (nx * ny), -1.0, 1.0)) : 0.0;
    }
    abs_deficit[v] = std::abs(2 * kPi - sum);
  }
  // Wedges of v among the triangles of charts a and b (joined across joined
  // edges), and whether v is interior to them (all its triangles there, all
  // its edges joined, not on the mesh boundary).
  auto wedges_at = [&](int v, int a, int b, bool* interior) {
    const int n = vt_off[v + 1] - vt_off[v];
    int in_set = 0, joined_edges = 0;
    std::array<int, 64> par;
    std::vector<int> big;
    int* P = par.data();
    if (n > 64) {
      big.resize(n);
      P = big.data();
    }
    for (int i = 0; i < n; ++i) P[i] = i;
    auto find = [&](int x) {
      while (P[x] != x) x = P[x] = P[P[x]];
      return x;
    };
    int comps = 0;
    for (int i = 0; i < n; ++i) {
      const int t = vt[vt_off[v] + i];
      const int c = chart_of(t);
      if (c != a && c != b) continue;
      ++in_set;
      ++comps;
    }
    for (int i = 0; i < n; ++i) {
      const int t = vt[vt_off[v] + i];
      const int c = chart_of(t);
      if (c != a && c != b) continue;
      for (int k = 0; k < 3; ++k) {
        const int e = m.tri_edges[t][k];
        if (m.edges[e][0] != v && m.edges[e][1] != v) continue;
        const int g = m.other_tri(e, t);
        if (g < t || !joined_now(e)) continue;  // once per edge
        const int cg = chart_of(g);
        if (cg != a && cg != b) continue;
        ++joined_edges;
        int j = 0;
        while (vt[vt_off[v] + j] != g) ++j;
        const int x = find(i), y = find(j);
        if (x != y) {
          P[std::max(x, y)] = std::min(x, y);
          --comps;
        }
      }
    }
    *interior = !vboundary[v] && in_set == n && joined_edges == n;
    return comps;
  };

  for (;;) {
    // Removable edges by the pair of charts they separate.
    std::vector<std::tuple<int, int, int>> pe;  // (a, b, e), a < b
    for (int e = 0; e < E; ++e) {
      if (cut[e] != 2) continue;
      const int a = chart_of(m.edge_tris[e][0]), b = chart_of(m.edge_tris[e][1]);
      if (a != b) pe.emplace_back(std::min(a, b), std::max(a, b), e);
    }
    std::sort(pe.begin(), pe.end());
    struct Join {
      double curv, length;
      int a, b, chi;
      std::vector<int> run;
    };
    std::vector<Join> joins;
    for (size_t i = 0; i < pe.size();) {
      size_t j = i;
      while (j < pe.size() && std::get<0>(pe[j]) == std::get<0>(pe[i]) && std::get<1>(pe[j]) == std::get<1>(pe[i])) ++j;
      const int a = std::get<0>(pe[i]), b = std::get<1>(pe[i]);
      // Runs: the shared edges connected through shared vertices that are
      // not on a model seam; take the longest.
      const int ne = static_cast<int>(j - i);
      UnionFind runs;
      runs.parent.resize(ne);
      std::iota(runs.parent.begin(), runs.parent.end(), 0);
      std::vector<std::pair<int, int>> at;  // (vertex, edge index)
      for (int k = 0; k < ne; ++k)
        for (int v : m.edges[std::get<2>(pe[i + k])])
          if (!on_seam[v]) at.push_back({v, k});
      std::sort(at.begin(), at.end());
      for (size_t k = 1; k < at.size(); ++k)
        if (at[k].first == at[k - 1].first) runs.unite(at[k].second, at[k - 1].second);
      std::vector<double> run_len(ne, 0);
      for (int k = 0; k < ne; ++k) run_len[runs.find(k)] += edge_length(m, std::get<2>(pe[i + k]));
      const int best = static_cast<int>(std::max_element(run_len.begin(), run_len.end()) - run_len.begin());
      Join jn{0, run_len[best], a, b, 0, {}};
      for (int k = 0; k < ne; ++k)
        if (runs.find(k) == best) jn.run.push_back(std::get<2>(pe[i + k]));
      // chi and curvature of a + b joined along the run, from the run's vertices.
      std::vector<int> verts;
      for (int e : jn.run) verts.insert(verts.end(), {m.edges[e][0], m.edges[e][1]});
      std::sort(verts.begin(), verts.end());
      verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
      int before = 0, after = 0;
      bool interior = false;
      for (int v : verts) before += wedges_at(v, a, b, &interior);
      for (int e : jn.run) cut[e] = 0;
      double dcurv = 0;
      for (int v : verts) {
        after += wedges_at(v, a, b, &interior);
        if (interior) dcurv += abs_deficit[v];
      }
      for (int e : jn.run) cut[e] = 2;
      // chi = V - E + F: E drops by the run's edges, V by the wedges merged.
      jn.chi = chi[a] + chi[b] + static_cast<int>(jn.run.size()) - (before - after);
      jn.curv = curv[a] + curv[b] + dcurv;
      if (jn.chi >= chi[a] + chi[b] - 1 && jn.curv <= max_curvature + 1e-9) joins.push_back(std::move(jn));
      i = j;
    }
    if (joins.empty()) break;
    std::sort(joins.begin(), joins.end(), [](const Join& x, const Join& y) {
      if (x.curv != y.curv) return x.curv < y.curv;
      if (x.length != y.length) return x.length > y.length;
      return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
    });
    std::vector<char> used(C0, 0);
    for (const Join& jn : joins) {
      if (used[jn.a] || used[jn.b]) continue;
      used[jn.a] = used[jn.b] = 1;
      for (int e : jn.run) cut[e] = 0;
      charts.unite(jn.a, jn.b);
      const int r = charts.find(jn.a);
      chi[r] = jn.chi;
      curv[r] = jn.curv;
    }
  }
  return result();
}

}  // namespace seamgen
