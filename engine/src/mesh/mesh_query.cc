// Connectivity, components, areas, normals and surface sampling.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <tuple>

#include "base/error.h"
#include "mesh/vec3.h"
#include "mesh/mesh.h"
#include "model/rng.h"

namespace seamgen {

namespace {
using detail::cross;
using detail::dot;
using detail::norm;
using detail::sub;
[[noreturn]] void internal(const std::string& what) {
  throw Error(ErrorCode::kInternal, "mesh is not manifold: " + what);
}
}  // namespace

int Mesh::find_edge(int a, int b) const {
  const std::array<int, 2> key = {std::min(a, b), std::max(a, b)};
  auto it = std::lower_bound(edges.begin(), edges.end(), key);
  return (it != edges.end() && *it == key) ? static_cast<int>(it - edges.begin()) : -1;
}

void build_connectivity(Mesh& m) {
  const int nt = static_cast<int>(m.tris.size());
  const int nv = static_cast<int>(m.positions.size());
  struct H {
    int lo, hi, t, k;
  };
  std::vector<H> h;
  h.reserve(3 * nt);
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.tris[t][k], b = m.tris[t][(k + 1) % 3];
      if (a < 0 || a >= nv || b < 0 || b >= nv || a == b) internal("bad triangle " + std::to_string(t));
      h.push_back({std::min(a, b), std::max(a, b), t, k});
    }
  std::sort(h.begin(), h.end(), [](const H& x, const H& y) {
    return std::tie(x.lo, x.hi, x.t, x.k) < std::tie(y.lo, y.hi, y.t, y.k);
  });
  m.edges.clear();
  m.edge_tris.clear();
  m.tri_edges.assign(nt, {-1, -1, -1});
  for (size_t i = 0; i < h.size();) {
    size_t j = i;
    while (j < h.size() && h[j].lo == h[i].lo && h[j].hi == h[i].hi) ++j;
    if (j - i > 2) internal("edge with more than two faces");
    if (j - i == 2 && m.tris[h[i].t][h[i].k] == m.tris[h[i + 1].t][h[i + 1].k])
      internal("inconsistent orientation");
    const int e = static_cast<int>(m.edges.size());
    m.edges.push_back({h[i].lo, h[i].hi});
    m.edge_tris.push_back({h[i].t, j - i == 2 ? h[i + 1].t : -1});
    for (size_t q = i; q < j; ++q) m.tri_edges[h[q].t][h[q].k] = e;
    i = j;
  }
  // 1-ring: next[a] = b for every triangle (v, a, b) around v.
  std::vector<int> off(nv + 1, 0);
  for (const auto& t : m.tris)
    for (int v : t) ++off[v + 1];
  std::partial_sum(off.begin(), off.end(), off.begin());
  std::vector<int> inc(off.back());
  {
    std::vector<int> fill(off.begin(), off.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int v : m.tris[t]) inc[fill[v]++] = t;
  }
  m.ring_offsets.assign(nv + 1, 0);
  m.ring.clear();
  std::vector<std::pair<int, int>> nx;  // (a, b) pairs of one vertex
  std::vector<int> values;              // their b, sorted
  for (int v = 0; v < nv; ++v) {
    nx.clear();
    for (int i = off[v]; i < off[v + 1]; ++i) {
      const auto& t = m.tris[inc[i]];
      int k = 0;
      while (t[k] != v) ++k;
      nx.push_back({t[(k + 1) % 3], t[(k + 2) % 3]});
    }
    std::sort(nx.begin(), nx.end());
    auto next_of = [&](int a) {
      auto it = std::lower_bound(nx.begin(), nx.end(), std::make_pair(a, -1));
      return (it != nx.end() && it->first == a) ? it->second : -1;
    };
    for (size_t i = 1; i < nx.size(); ++i)
      if (nx[i].first == nx[i - 1].first) internal("vertex " + std::to_string(v) + " has two fans");
    // Start: a key that is nobody's value (boundary), else the smallest position.
    values.clear();
    for (const auto& q : nx) values.push_back(q.second);
    std::sort(values.begin(), values.end());
    int start = -1;
    for (const auto& [a, b] : nx) {
      const bool is_value = std::binary_search(values.begin(), values.end(), a);
      if (!is_value) {
        if (start >= 0) internal("vertex " + std::to_string(v) + " has two fans");
        start = a;
      }
    }
    const bool interior = start < 0;
    if (interior) {
      for (const auto& q : nx)
        if (start < 0 || position_less(m.positions[q.first], m.positions[start])) start = q.first;
    }
    const size_t before = m.ring.size();
    for (int a = start;;) {
      m.ring.push_back(a);
      const int b = next_of(a);
      if (b < 0 || (interior && b == start)) break;
      a = b;
      if (m.ring.size() - before > nx.size() + 1) internal("vertex " + std::to_string(v) + " ring loops");
    }
    const size_t expect = nx.size() + (interior ? 0 : 1);
    if (nv > 0 && !nx.empty() && m.ring.size() - before != expect)
      internal("vertex " + std::to_string(v) + " has two fans");
    m.ring_offsets[v + 1] = static_cast<int>(m.ring.size());
  }
}

int label_charts(const Mesh& m, const std::vector<uint8_t>& cut, std::vector<int>& label,
                 const std::vector<uint8_t>* skip) {
  const int nt = static_cast<int>(m.tris.size());
  label.assign(nt, -1);
  int n = 0;
  std::vector<int> stack;
  for (int s = 0; s < nt; ++s) {
    if (label[s] >= 0 || (skip && (*skip)[s])) continue;
    label[s] = n;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int e : m.tri_edges[t]) {
        if (!cut.empty() && cut[e]) continue;
        for (int u : m.edge_tris[e])
          if (u >= 0 && label[u] < 0 && !(skip && (*skip)[u])) {
            label[u] = n;
            stack.push_back(u);
          }
      }
    }
    ++n;
  }
  return n;
}

int connected_components(const Mesh& m, std::vector<int>& comp) { return label_charts(m, {}, comp); }

Mesh extract_component(const Mesh& m, const std::vector<int>& comp, int c, std::vector<int>* local_to_parent) {
  Mesh out;
  std::vector<int> id(m.positions.size(), -1);
  std::vector<int> parent;
  for (size_t t = 0; t < m.tris.size(); ++t) {
    if (comp[t] != c) continue;
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const int v = m.tris[t][k];
      if (id[v] < 0) {
        id[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(m.positions[v]);
        out.vertex_input.push_back(m.vertex_input[v]);
        parent.push_back(v);
      }
      tri[k] = id[v];
    }
    out.tris.push_back(tri);
    out.tri_input_face.push_back(m.tri_input_face[t]);
    if (!m.tri_input_corner.empty()) out.tri_input_corner.push_back(m.tri_input_corner[t]);
    out.tri_uv.push_back(m.tri_uv[t]);
    out.tri_has_uv.push_back(m.tri_has_uv[t]);
    out.has_uv = out.has_uv || m.tri_has_uv[t];
  }
  build_connectivity(out);
  if (local_to_parent) *local_to_parent = std::move(parent);
  return out;
}

double dihedral_degrees(const Mesh& m, int e) {
  const auto& et = m.edge_tris[e];
  if (et[1] < 0) return 0;
  const Vec3 a = triangle_normal(m, et[0]), b = triangle_normal(m, et[1]);
  if ((a[0] == 0 && a[1] == 0 && a[2] == 0) || (b[0] == 0 && b[1] == 0 && b[2] == 0)) return 0;
  const double d = std::clamp(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0, 1.0);
  return std::acos(d) * (180.0 / 3.14159265358979323846);
}

double triangle_area(const Mesh& m, int t) {
  const auto& T = m.tris[t];
  return 0.5 * norm(cross(sub(m.positions[T[1]], m.positions[T[0]]), sub(m.positions[T[2]], m.positions[T[0]])));
}

Vec3 triangle_normal(const Mesh& m, int t) {
  const auto& T = m.tris[t];
  Vec3 n = cross(sub(m.positions[T[1]], m.positions[T[0]]), sub(m.positions[T[2]], m.positions[T[0]]));
  const double l = norm(n);
  if (l <= 0) return {0, 0, 0};
  return {n[0] / l, n[1] / l, n[2] / l};
}

double surface_area(const Mesh& m) {
  double a = 0;
  for (size_t t = 0; t < m.tris.size(); ++t) a += triangle_area(m, static_cast<int>(t));
  return a;
}

std::vector<Vec3> vertex_normals(const Mesh& m) {
  std::vector<Vec3> n(m.positions.size(), {0, 0, 0});
  for (const auto& T : m.tris) {
    const Vec3 c = cross(sub(m.positions[T[1]], m.positions[T[0]]), sub(m.positions[T[2]], m.positions[T[0]]));
    for (int v : T)
      for (int d = 0; d < 3; ++d) n[v][d] += c[d];
  }
  for (auto& x : n) {
    const double l = norm(x);
    if (l > 0) x = {x[0] / l, x[1] / l, x[2] / l};
    else x = {0, 0, 1};
  }
  return n;
}

PointSample sample_surface(const Mesh& m, size_t count, uint64_t seed) {
  PointSample s;
  const size_t nt = m.tris.size();
  if (nt == 0 || count == 0) return s;
  std::vector<double> cdf(nt);
  double acc = 0;
  for (size_t t = 0; t < nt; ++t) cdf[t] = (acc += triangle_area(m, static_cast<int>(t)));
  Pcg32 rng(seed);
  s.points.reserve(count);
  s.normals.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const double r = rng.next_double() * acc;
    size_t t = std::upper_bound(cdf.begin(), cdf.end(), r) - cdf.begin();
    if (t >= nt) t = nt - 1;
    const double r1 = std::sqrt(rng.next_double()), r2 = rng.next_double();
    const auto& T = m.tris[t];
    const Vec3 &a = m.positions[T[0]], &b = m.positions[T[1]], &c = m.positions[T[2]];
    Vec3 p;
    for (int d = 0; d < 3; ++d) p[d] = (1 - r1) * a[d] + r1 * (1 - r2) * b[d] + r1 * r2 * c[d];
    s.points.push_back(p);
    s.normals.push_back(triangle_normal(m, static_cast<int>(t)));
  }
  return s;
}

}  // namespace seamgen
