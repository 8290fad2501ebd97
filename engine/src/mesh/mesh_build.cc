// build_mesh: weld, clean, triangulate, orient, make manifold.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include "base/error.h"
#include "mesh/vec3.h"
#include "mesh/mesh.h"
#include "mesh/triangulate.h"
#include "mesh/union_find.h"

namespace seamgen {

namespace {

using detail::cross;
using detail::dot;
using detail::norm;
using detail::sub;

// Greedy weld in input order: each referenced vertex joins the first earlier
// representative within `tol`, else becomes a representative itself.
std::vector<int> weld(const std::vector<Vec3>& pos, const std::vector<uint8_t>& used, double tol,
                      std::vector<int>& rep_input) {
  std::vector<int> map(pos.size(), -1);
  struct KeyHash {
    size_t operator()(const std::array<int64_t, 3>& k) const {
      uint64_t h = 1469598103934665603ULL;
      for (int64_t v : k) h = (h ^ static_cast<uint64_t>(v)) * 1099511628211ULL;
      return h;
    }
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<int>, KeyHash> grid;
  std::unordered_map<std::array<int64_t, 3>, int, KeyHash> exact;
  const double inv = tol > 0 ? 1.0 / tol : 0.0;
  for (size_t i = 0; i < pos.size(); ++i) {
    if (!used[i]) continue;
    const Vec3& p = pos[i];
    if (tol <= 0) {
      std::array<int64_t, 3> k;
      for (int d = 0; d < 3; ++d) std::memcpy(&k[d], &p[d], sizeof(double));
      auto it = exact.find(k);
      if (it != exact.end()) { map[i] = it->second; continue; }
      map[i] = static_cast<int>(rep_input.size());
      exact.emplace(k, map[i]);
      rep_input.push_back(static_cast<int>(i));
      continue;
    }
    const std::array<int64_t, 3> c = {static_cast<int64_t>(std::floor(p[0] * inv)),
                                      static_cast<int64_t>(std::floor(p[1] * inv)),
                                      static_cast<int64_t>(std::floor(p[2] * inv))};
    int best = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int w : it->second) {
            if (norm(sub(pos[rep_input[w]], p)) <= tol && (best < 0 || w < best)) best = w;
          }
        }
    if (best >= 0) { map[i] = best; continue; }
    map[i] = static_cast<int>(rep_input.size());
    grid[c].push_back(map[i]);
    rep_input.push_back(static_cast<int>(i));
  }
  return map;
}

struct Tri {
  std::array<int, 3> v;
  double area;
  std::array<Vec2, 3> uv;
  bool has_uv;
  int input_face;
  std::array<uint32_t, 3> corner;  // input corner index per triangle corner
};

// One half-edge record per triangle corner edge, sorted by undirected key.
struct HalfEdge {
  int lo, hi, tri, k;
};
std::vector<HalfEdge> half_edges(const std::vector<Tri>& tris) {
  std::vector<HalfEdge> h;
  h.reserve(tris.size() * 3);
  for (int t = 0; t < static_cast<int>(tris.size()); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = tris[t].v[k], b = tris[t].v[(k + 1) % 3];
      h.push_back({std::min(a, b), std::max(a, b), t, k});
    }
  std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    if (x.tri != y.tri) return x.tri < y.tri;
    return x.k < y.k;
  });
  return h;
}

bool same_direction(const std::vector<Tri>& tris, const HalfEdge& x, const HalfEdge& y) {
  return tris[x.tri].v[x.k] == tris[y.tri].v[y.k];
}

void flip(Tri& t) {
  std::swap(t.v[1], t.v[2]);
  std::swap(t.uv[1], t.uv[2]);
  std::swap(t.corner[1], t.corner[2]);
}

// One repair pass; returns true if anything changed. `origin` maps every
// vertex (copies included) to its welded vertex.
bool manifold_pass(std::vector<Tri>& tris, std::vector<int>& origin, bool first, RepairReport& rep) {
  const int nt = static_cast<int>(tris.size());
  bool changed = false;
  // (b) adjacency: two faces per edge; on an edge with more, two stay
  // joined (see below) and the others are detached along that edge.
  std::vector<std::array<int, 3>> nbr(nt, {-1, -1, -1});
  auto h = half_edges(tris);
  for (size_t i = 0; i < h.size();) {
    size_t j = i;
    while (j < h.size() && h[j].lo == h[i].lo && h[j].hi == h[i].hi) ++j;
    const size_t c = j - i;
    if (c >= 2) {
      // The lowest triangle joins the next lowest that runs the edge the
      // other way (agreeing orientation), else simply the next lowest.
      size_t mate = i + 1;
      for (size_t q = i + 1; q < j; ++q)
        if (!same_direction(tris, h[i], h[q])) {
          mate = q;
          break;
        }
      nbr[h[i].tri][h[i].k] = h[mate].tri;
      nbr[h[mate].tri][h[mate].k] = h[i].tri;
    }
    if (c > 2) {
      if (first) ++rep.nonmanifold_edges;
      changed = true;
    }
    i = j;
  }
  // (c) orientation: breadth-first from the lowest triangle of each piece;
  // a neighbour sharing an edge in the same direction is re-wound; where the
  // surface cannot be oriented (Moebius) the adjacency is cut.
  auto edge_to = [&](int t, int u) {
    for (int k = 0; k < 3; ++k)
      if (nbr[t][k] == u) return k;
    return -1;
  };
  std::vector<int8_t> fl(nt, -1);
  std::vector<int> queue;
  for (int s = 0; s < nt; ++s) {
    if (fl[s] >= 0) continue;
    fl[s] = 0;
    queue.assign(1, s);
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const int t = queue[qi];
      for (int k = 0; k < 3; ++k) {
        const int u = nbr[t][k];
        if (u < 0) continue;
        const int ku = edge_to(u, t);
        const bool same = tris[t].v[k] == tris[u].v[ku];
        const int want = fl[t] ^ (same ? 1 : 0);
        if (fl[u] < 0) {
          fl[u] = static_cast<int8_t>(want);
          queue.push_back(u);
        } else if (fl[u] != want) {
          nbr[t][k] = -1;
          nbr[u][ku] = -1;
          changed = true;
        }
      }
    }
  }
  // Each piece keeps the winding most of its area had in the input.
  {
    std::vector<int> root(nt, -1);
    std::vector<double> area_flipped(nt, 0.0), area_total(nt, 0.0);
    for (int s = 0; s < nt; ++s) {
      if (root[s] >= 0) continue;
      queue.assign(1, s);
      root[s] = s;
      for (size_t qi = 0; qi < queue.size(); ++qi)
        for (int u : nbr[queue[qi]])
          if (u >= 0 && root[u] < 0) {
            root[u] = s;
            queue.push_back(u);
          }
    }
    for (int t = 0; t < nt; ++t) {
      area_total[root[t]] += tris[t].area;
      if (fl[t] == 1) area_flipped[root[t]] += tris[t].area;
    }
    for (int t = 0; t < nt; ++t)
      if (area_flipped[root[t]] > 0.5 * area_total[root[t]]) fl[t] ^= 1;
  }
  for (int t = 0; t < nt; ++t) {
    if (fl[t] != 1) continue;
    flip(tris[t]);
    // corner edges (0,1,2) of (a,b,c) become edges (2,1,0) of (a,c,b)
    std::swap(nbr[t][0], nbr[t][2]);
    ++rep.flipped_faces;
    changed = true;
  }
  // (d) split every vertex whose triangles form more than one fan.
  const int nv = static_cast<int>(origin.size());
  std::vector<int> off(nv + 1, 0);
  for (const auto& t : tris)
    for (int v : t.v) ++off[v + 1];
  std::partial_sum(off.begin(), off.end(), off.begin());
  std::vector<int> inc(off.back());
  {
    std::vector<int> fill(off.begin(), off.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int v : tris[t].v) inc[fill[v]++] = t;
  }
  std::vector<int> local(nt, -1);
  for (int v = 0; v < nv; ++v) {
    const int b = off[v], e = off[v + 1];
    if (e - b <= 1) continue;
    for (int i = b; i < e; ++i) local[inc[i]] = i - b;
    UnionFind uf(e - b);
    for (int i = b; i < e; ++i) {
      const int t = inc[i];
      int kv = 0;
      while (tris[t].v[kv] != v) ++kv;
      for (int k : {kv, (kv + 2) % 3}) {
        const int u = nbr[t][k];
        if (u >= 0 && local[u] >= 0) uf.unite(i - b, local[u]);
      }
    }
    // Groups in order of their lowest triangle; the first keeps v.
    std::vector<int> group_vertex(e - b, -1);
    bool first_group = true;
    for (int i = b; i < e; ++i) {
      const int r = uf.find(i - b);
      if (group_vertex[r] < 0) {
        if (first_group) {
          group_vertex[r] = v;
          first_group = false;
        } else {
          group_vertex[r] = static_cast<int>(origin.size());
          origin.push_back(origin[v]);
          ++rep.split_vertices;
          changed = true;
        }
      }
      const int t = inc[i];
      for (int& w : tris[t].v)
        if (w == v) w = group_vertex[r];
    }
    for (int i = b; i < e; ++i) local[inc[i]] = -1;
  }
  // (e) last resort: a triangle that still shares an edge with two others,
  // or shares it in the same direction, gets vertices of its own.
  h = half_edges(tris);
  std::vector<uint8_t> detach(nt, 0);
  for (size_t i = 0; i < h.size();) {
    size_t j = i;
    while (j < h.size() && h[j].lo == h[i].lo && h[j].hi == h[i].hi) ++j;
    if (j - i == 2 && same_direction(tris, h[i], h[i + 1])) detach[h[i + 1].tri] = 1;
    for (size_t m = i + 2; m < j; ++m) detach[h[m].tri] = 1;
    i = j;
  }
  for (int t = 0; t < nt; ++t) {
    if (!detach[t]) continue;
    for (int& w : tris[t].v) {
      const int copy = static_cast<int>(origin.size());
      origin.push_back(origin[w]);
      w = copy;
    }
    ++rep.detached_faces;
    changed = true;
  }
  return changed;
}

}  // namespace

std::string RepairReport::summary() const {
  std::ostringstream s;
  s << input_vertices << " vertices, " << input_faces << " faces read; " << triangles << " triangles kept";
  auto item = [&](size_t n, const char* what) {
    if (n) s << "; " << n << ' ' << what;
  };
  item(welded_vertices, "vertices welded");
  item(unreferenced_vertices, "unused vertices ignored");
  item(polygons_triangulated, "polygons triangulated");
  item(degenerate_faces, "degenerate faces dropped");
  item(duplicate_faces, "duplicate faces dropped");
  item(double_sided_faces, "back faces of double-sided copies dropped");
  item(flipped_faces, "faces re-wound");
  item(nonmanifold_edges, "non-manifold edges separated");
  item(split_vertices, "vertex copies made at non-manifold vertices");
  item(detached_faces, "faces detached");
  return s.str();
}

Mesh build_mesh(const InputMesh& in, const BuildOptions& opt, RepairReport* report) {
  RepairReport rep;
  const size_t nv = in.positions.size();
  const size_t nf = in.num_faces();
  rep.input_vertices = nv;
  rep.input_faces = nf + in.reader_skipped_faces;
  rep.degenerate_faces = in.reader_skipped_faces;
  const std::string where = in.path.empty() ? std::string("mesh") : in.path;
  if (nf == 0) throw Error(ErrorCode::kInvalidMesh, where + ": the mesh has no faces");
  for (size_t i = 0; i < nv; ++i)
    for (double c : in.positions[i])
      if (!std::isfinite(c))
        throw Error(ErrorCode::kInvalidMesh,
                    where + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
  std::vector<uint8_t> used(nv, 0);
  for (size_t f = 0; f < nf; ++f)
    for (uint32_t c = in.face_offsets[f]; c < in.face_offsets[f + 1]; ++c) {
      const int64_t v = in.corner_vertex[c];
      if (v < 0 || static_cast<uint64_t>(v) >= nv)
        throw Error(ErrorCode::kInvalidMesh,
                    where + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                        ", but there are " + std::to_string(nv) + " vertices");
      used[v] = 1;
    }
  Vec3 lo = {INFINITY, INFINITY, INFINITY}, hi = {-INFINITY, -INFINITY, -INFINITY};
  size_t nused = 0;
  for (size_t i = 0; i < nv; ++i) {
    if (!used[i]) continue;
    ++nused;
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], in.positions[i][d]);
      hi[d] = std::max(hi[d], in.positions[i][d]);
    }
  }
  rep.unreferenced_vertices = nv - nused;
  const double diag = norm(sub(hi, lo));
  std::vector<int> rep_input;
  const std::vector<int> wmap = weld(in.positions, used, opt.weld_tolerance * diag, rep_input);
  rep.welded_vertices = nused - rep_input.size();

  // Triangulate by shape (a fan for convex polygons, ear clipping for the
  // rest: triangulate.h), drop degenerate triangles.
  const double min_area = 0.5 * std::pow(opt.area_tolerance * diag, 2);
  std::vector<Tri> tris;
  std::vector<Vec3> poly;
  std::vector<std::array<uint32_t, 3>> local;
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t b = in.face_offsets[f], n = in.face_offsets[f + 1] - b;
    if (n < 3) {
      ++rep.degenerate_faces;
      continue;
    }
    if (n > 3) {
      ++rep.polygons_triangulated;
      poly.resize(n);
      for (uint32_t k = 0; k < n; ++k) poly[k] = in.positions[in.corner_vertex[b + k]];
      local = triangulate_polygon(poly);
    } else {
      local.assign(1, {0, 1, 2});
    }
    for (const auto& lt : local) {
      const uint32_t cs[3] = {b + lt[0], b + lt[1], b + lt[2]};
      Tri t;
      t.has_uv = true;
      t.input_face = static_cast<int>(f);
      for (int k = 0; k < 3; ++k) {
        t.v[k] = wmap[in.corner_vertex[cs[k]]];
        t.uv[k] = in.corner_uv[cs[k]];
        t.has_uv = t.has_uv && in.corner_has_uv[cs[k]];
        t.corner[k] = cs[k];
      }
      const auto& P = [&](int k) -> const Vec3& { return in.positions[rep_input[t.v[k]]]; };
      if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2] ||
          (t.area = 0.5 * norm(cross(sub(P(1), P(0)), sub(P(2), P(0))))) <= min_area) {
        ++rep.degenerate_faces;
        continue;
      }
      tris.push_back(t);
    }
  }
  // Duplicates: the first triangle on a vertex set wins.
  {
    std::unordered_map<uint64_t, std::vector<int>> seen;
    std::vector<Tri> kept;
    kept.reserve(tris.size());
    for (const Tri& t : tris) {
      std::array<int, 3> s = t.v;
      std::sort(s.begin(), s.end());
      const uint64_t key = (static_cast<uint64_t>(s[0]) * 2654435761ULL) ^
                           (static_cast<uint64_t>(s[1]) << 21) ^ (static_cast<uint64_t>(s[2]) << 42);
      auto& bucket = seen[key];
      bool dup = false;
      for (int j : bucket) {
        std::array<int, 3> o = kept[j].v;
        std::sort(o.begin(), o.end());
        if (o != s) continue;
        // same winding iff some rotation of one equals the other
        const auto& a = t.v;
        const auto& c = kept[j].v;
        const bool same = (a == c) || (a[0] == c[1] && a[1] == c[2] && a[2] == c[0]) ||
                          (a[0] == c[2] && a[1] == c[0] && a[2] == c[1]);
        if (same) ++rep.duplicate_faces; else ++rep.double_sided_faces;
        dup = true;
        break;
      }
      if (dup) continue;
      bucket.push_back(static_cast<int>(kept.size()));
      kept.push_back(t);
    }
    tris.swap(kept);
  }
  if (tris.empty())
    throw Error(ErrorCode::kInvalidMesh, where + ": no non-degenerate face left (" + std::to_string(nf) +
                                             " faces, all degenerate or duplicate)");

  std::vector<int> origin(rep_input.size());
  std::iota(origin.begin(), origin.end(), 0);
  bool first = true;
  for (int pass = 0; pass < 16; ++pass) {
    if (!manifold_pass(tris, origin, first, rep)) break;
    first = false;
  }

  // Compact vertices (drop those only degenerate faces used), keep id order.
  std::vector<int> newid(origin.size(), -1);
  for (const Tri& t : tris)
    for (int v : t.v) newid[v] = 0;
  Mesh m;
  for (size_t v = 0; v < origin.size(); ++v) {
    if (newid[v] < 0) continue;
    newid[v] = static_cast<int>(m.positions.size());
    m.positions.push_back(in.positions[rep_input[origin[v]]]);
    m.vertex_input.push_back(rep_input[origin[v]]);
  }
  m.tris.reserve(tris.size());
  for (const Tri& t : tris) {
    m.tris.push_back({newid[t.v[0]], newid[t.v[1]], newid[t.v[2]]});
    m.tri_uv.push_back(t.uv);
    m.tri_has_uv.push_back(t.has_uv ? 1 : 0);
    m.tri_input_face.push_back(t.input_face);
    m.tri_input_corner.push_back(t.corner);
    m.has_uv = m.has_uv || t.has_uv;
  }
  m.input_to_vertex.assign(nv, -1);
  for (size_t v = m.vertex_input.size(); v-- > 0;) m.input_to_vertex[m.vertex_input[v]] = static_cast<int>(v);
  for (size_t i = 0; i < nv; ++i)
    if (used[i] && m.input_to_vertex[i] < 0 && wmap[i] >= 0) {
      // a welded-away input vertex: the mesh vertex of its representative
      const int r = rep_input[wmap[i]];
      m.input_to_vertex[i] = m.input_to_vertex[r];
    }
  rep.triangles = m.tris.size();
  build_connectivity(m);
  if (report) *report = rep;
  return m;
}

}  // namespace seamgen
