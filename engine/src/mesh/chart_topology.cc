// ChartTopology (chart_topology.h).
#include "mesh/chart_topology.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mesh/vec3.h"

namespace seamgen {

using detail::dot;
using detail::norm;
using detail::sub;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace


ChartTopology::ChartTopology(const Mesh& m) : m_(m) {
  const size_t V = m.num_vertices(), F = m.num_tris();
  uf_.parent.resize(3 * F);
  std::iota(uf_.parent.begin(), uf_.parent.end(), 0);
  count_.assign(3 * F, 0);
  deficit_.assign(V, 2 * kPi);
  faces_at_.assign(V, 0);
  boundary_.assign(V, 0);
  joined_at_.assign(V, 0);
  for (size_t t = 0; t < F; ++t) {
    const auto& T = m.tris[t];
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = sub(m.positions[T[(k + 1) % 3]], m.positions[T[k]]);
      const Vec3 b = sub(m.positions[T[(k + 2) % 3]], m.positions[T[k]]);
      const double na = norm(a), nb = norm(b);
      const double c = na > 0 && nb > 0 ? std::clamp(dot(a, b) / (na * nb), -1.0, 1.0) : 1.0;
      deficit_[T[k]] -= std::acos(c);
      ++faces_at_[T[k]];
    }
  }
  for (size_t e = 0; e < m.edges.size(); ++e)
    if (m.is_boundary_edge(static_cast<int>(e))) boundary_[m.edges[e][0]] = boundary_[m.edges[e][1]] = 1;
}

std::pair<int, double> ChartTopology::eval(const std::vector<int>& faces, const std::function<bool(int)>& joined) {
  int J = 0;
  for (int t : faces)
    for (int k = 0; k < 3; ++k) {
      const int e = m_.tri_edges[t][k];
      const int g = m_.other_tri(e, t);
      if (g < t || !joined(e)) continue;  // each joined edge once, from its lower triangle
      ++J;
      for (int v : {m_.edges[e][0], m_.edges[e][1]}) {
        uf_.unite(3 * t + m_.corner_of(t, v), 3 * g + m_.corner_of(g, v));
        ++joined_at_[v];
      }
    }
  int V = 0;
  for (int t : faces)
    for (int k = 0; k < 3; ++k) {
      const int r = uf_.find(3 * t + k);
      if (count_[r]++ == 0) ++V;
    }
  double curv = 0;
  for (int t : faces)
    for (int k = 0; k < 3; ++k) {
      const int c = 3 * t + k;
      if (uf_.find(c) != c) continue;  // one visit per wedge (its root corner)
      const int v = m_.tris[t][k];
      if (!boundary_[v] && count_[c] == faces_at_[v] && joined_at_[v] == faces_at_[v]) curv += std::abs(deficit_[v]);
    }
  for (int t : faces)
    for (int k = 0; k < 3; ++k) {
      count_[3 * t + k] = 0;
      uf_.parent[3 * t + k] = 3 * t + k;
      joined_at_[m_.tris[t][k]] = 0;
    }
  const int F = static_cast<int>(faces.size());
  return {V - (3 * F - J) + F, curv};
}

}  // namespace seamgen
