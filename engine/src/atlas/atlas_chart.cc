// Charts: cutting along seams, wedges, topology, make_disk cut graphs, and
// splitting a chart in two.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "atlas/atlas_internal.h"
#include "base/error.h"
#include "mesh/union_find.h"

namespace seamgen::atlas_detail {

std::vector<std::vector<int>> charts_from_cuts(const Mesh& mesh, const std::vector<uint8_t>& cut) {
  std::vector<int> id;
  std::vector<std::vector<int>> out(label_charts(mesh, cut, id));
  for (size_t t = 0; t < mesh.num_tris(); ++t) out[id[t]].push_back(static_cast<int>(t));
  return out;
}

ChartMesh build_chart(const Mesh& mesh, const std::vector<uint8_t>& cut,
                      const std::vector<int>& tris) {
  ChartMesh c;
  c.tri_global = tris;
  const int nt = static_cast<int>(tris.size());
  std::unordered_map<int, int> local;
  local.reserve(tris.size() * 2);
  for (int i = 0; i < nt; ++i) local[tris[i]] = i;
  // Wedges: union the corners of a vertex across uncut edges inside the chart.
  UnionFind uf(3 * tris.size());
  for (int i = 0; i < nt; ++i) {
    const int t = tris[i];
    for (int k = 0; k < 3; ++k) {
      const int e = mesh.tri_edges[t][k];
      if (cut[e]) continue;
      const int t2 = mesh.other_tri(e, t);
      if (t2 < 0) continue;
      auto it = local.find(t2);
      if (it == local.end()) continue;
      const int j = it->second;
      for (int v : {mesh.tris[t][k], mesh.tris[t][(k + 1) % 3]})
        uf.unite(3 * i + mesh.corner_of(t, v), 3 * j + mesh.corner_of(t2, v));
    }
  }
  std::vector<int> vid(3 * tris.size(), -1);
  c.tris.resize(nt);
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) {
      const int r = uf.find(3 * i + k);
      if (vid[r] < 0) {
        vid[r] = static_cast<int>(c.pos.size());
        const int v = mesh.tris[tris[i]][k];
        c.pos.push_back(mesh.positions[v]);
        c.vert_global.push_back(v);
      }
      c.tris[i][k] = vid[r];
    }
  // Edges.
  std::unordered_map<int64_t, int> edge_id;
  edge_id.reserve(tris.size() * 3);
  c.tri_edges.resize(nt);
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) {
      int a = c.tris[i][k], b = c.tris[i][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      const int64_t key = (static_cast<int64_t>(a) << 32) | static_cast<uint32_t>(b);
      auto [it, fresh] = edge_id.emplace(key, static_cast<int>(c.edges.size()));
      if (fresh) {
        c.edges.push_back({a, b});
        c.edge_tris.push_back({i, -1});
        c.edge_global.push_back(mesh.tri_edges[tris[i]][k]);
      } else {
        auto& et = c.edge_tris[it->second];
        if (et[1] >= 0) throw Error(ErrorCode::kInternal, "atlas: chart edge with three triangles");
        et[1] = i;
      }
      c.tri_edges[i][k] = it->second;
    }
  // Boundary loops, following the winding of their triangles.
  c.on_boundary.assign(c.nv(), 0);
  std::vector<int> next(c.nv(), -1);
  size_t boundary_edges = 0;
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) {
      const int e = c.tri_edges[i][k];
      if (c.edge_tris[e][1] >= 0) continue;
      const int a = c.tris[i][k], b = c.tris[i][(k + 1) % 3];
      if (next[a] >= 0) throw Error(ErrorCode::kInternal, "atlas: chart vertex with two fans");
      next[a] = b;
      c.on_boundary[a] = 1;
      ++boundary_edges;
    }
  std::vector<uint8_t> seen(c.nv(), 0);
  for (size_t v = 0; v < c.nv(); ++v) {
    if (next[v] < 0 || seen[v]) continue;
    std::vector<int> loop;
    int x = static_cast<int>(v);
    while (!seen[x]) {
      seen[x] = 1;
      loop.push_back(x);
      x = next[x];
      if (x < 0) throw Error(ErrorCode::kInternal, "atlas: open chart boundary");
    }
    c.boundary_loops.push_back(std::move(loop));
  }
  const int chi = static_cast<int>(c.nv()) - static_cast<int>(c.edges.size()) + nt;
  c.genus = (2 - static_cast<int>(c.boundary_loops.size()) - chi) / 2;
  (void)boundary_edges;
  return c;
}

std::vector<double> cut_weights(const ChartMesh& c, const std::vector<uint8_t>* forbid) {
  std::vector<Vec3> n(c.nt());
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& f = c.tris[t];
    Vec3 x = cross3(sub3(c.pos[f[1]], c.pos[f[0]]), sub3(c.pos[f[2]], c.pos[f[0]]));
    const double l = norm3(x);
    n[t] = l > 0 ? Vec3{x[0] / l, x[1] / l, x[2] / l} : Vec3{0, 0, 0};
  }
  std::vector<double> w(c.edges.size());
  for (size_t e = 0; e < c.edges.size(); ++e) {
    const double len = norm3(sub3(c.pos[c.edges[e][0]], c.pos[c.edges[e][1]]));
    double factor = 1;
    const int t0 = c.edge_tris[e][0], t1 = c.edge_tris[e][1];
    if (t1 >= 0) {
      const double sharp = std::clamp((1 - dot3(n[t0], n[t1])) / 2, 0.0, 1.0);  // 0 flat .. 1 folded
      // Concave: the far vertex of t1 lies above t0's plane.
      int far = -1;
      for (int k = 0; k < 3; ++k)
        if (c.tris[t1][k] != c.edges[e][0] && c.tris[t1][k] != c.edges[e][1]) far = c.tris[t1][k];
      const bool concave =
          far >= 0 && dot3(n[t0], sub3(c.pos[far], c.pos[c.edges[e][0]])) > 1e-12 * (len + 1e-300);
      factor = 1 / (1 + 8 * sharp);
      if (concave) factor *= 0.7;
    }
    w[e] = std::max(len, 1e-12) * factor;
    if (forbid && (*forbid)[c.edge_global[e]]) w[e] *= kForbiddenWeight;
  }
  return w;
}

namespace {

// Each vertex's incident edges (interior edges only when `interior`).
std::vector<std::vector<int>> vertex_edges(const ChartMesh& c, bool interior) {
  std::vector<std::vector<int>> ve(c.nv());
  for (size_t e = 0; e < c.edges.size(); ++e)
    if (!interior || c.edge_tris[e][1] >= 0) {
      ve[c.edges[e][0]].push_back(static_cast<int>(e));
      ve[c.edges[e][1]].push_back(static_cast<int>(e));
    }
  return ve;
}
// Edge e's end other than v.
int other_end(const ChartMesh& c, int e, int v) { return c.edges[e][0] == v ? c.edges[e][1] : c.edges[e][0]; }

}  // namespace

std::vector<int> disk_cut(const ChartMesh& c, const std::vector<uint8_t>* forbid) {
  const int nv = static_cast<int>(c.nv());
  const std::vector<double> w = cut_weights(c, forbid);
  auto forbidden = [&](int e) { return forbid && (*forbid)[c.edge_global[e]]; };
  const std::vector<std::vector<int>> ve = vertex_edges(c, false);
  auto other = [&](int e, int v) { return other_end(c, e, v); };
  // Shortest-path tree (Dijkstra) from all boundary vertices, or from one
  // root of a closed chart (the lexicographically smallest position).
  std::vector<double> dist(nv, 1e300);
  std::vector<int> parent(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  if (c.closed()) {
    int root = 0;
    for (int v = 1; v < nv; ++v)
      if (position_less(c.pos[v], c.pos[root])) root = v;
    dist[root] = 0;
    pq.push({0, root});
  } else {
    for (int v = 0; v < nv; ++v)
      if (c.on_boundary[v]) {
        dist[v] = 0;
        pq.push({0, v});
      }
  }
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[v]) continue;
    for (int e : ve[v]) {
      const int u = other(e, v);
      const double nd = d + w[e];
      if (nd < dist[u]) {
        dist[u] = nd;
        parent[u] = e;
        pq.push({nd, u});
      }
    }
  }
  std::vector<uint8_t> in_tree(c.edges.size(), 0);
  for (int v = 0; v < nv; ++v)
    if (parent[v] >= 0) in_tree[parent[v]] = 1;
  // Greedy dual spanning tree: keep the edges with the longest loops in it,
  // so the leftover edges close the shortest loops.
  std::vector<int> cand;
  for (size_t e = 0; e < c.edges.size(); ++e)
    if (!in_tree[e] && c.edge_tris[e][1] >= 0) cand.push_back(static_cast<int>(e));
  std::vector<double> key(c.edges.size(), 0);
  for (int e : cand) key[e] = dist[c.edges[e][0]] + dist[c.edges[e][1]] + w[e];
  std::sort(cand.begin(), cand.end(), [&](int a, int b) { return key[a] != key[b] ? key[a] > key[b] : a < b; });
  UnionFind uf(c.nt());
  std::vector<uint8_t> cutm(c.edges.size(), 0);
  std::vector<int> out;
  auto mark = [&](int e) {
    if (!cutm[e]) {
      cutm[e] = 1;
      out.push_back(e);
    }
  };
  for (int e : cand) {
    if (uf.unite(c.edge_tris[e][0], c.edge_tris[e][1])) continue;
    // Leftover edge: its loop through the tree.
    mark(e);
    for (int v : {c.edges[e][0], c.edges[e][1]})
      for (int x = v; parent[x] >= 0; x = other(parent[x], x)) mark(parent[x]);
  }
  if (c.closed() && out.empty()) {
    // Genus 0 and closed: open along a path between two far vertices.
    // The path runs over allowed edges only when any exists (from a vertex
    // on one); else over all.
    int start = 0;
    bool avoid = false;
    for (size_t e = 0; e < c.edges.size() && forbid; ++e)
      if (!forbidden(static_cast<int>(e))) {
        start = c.edges[e][0];
        avoid = true;
        break;
      }
    auto farthest = [&](int s, std::vector<int>& par) {
      std::vector<double> d(nv, 1e300);
      par.assign(nv, -1);
      d[s] = 0;
      std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
      q.push({0, s});
      while (!q.empty()) {
        auto [dd, v] = q.top();
        q.pop();
        if (dd > d[v]) continue;
        for (int e : ve[v]) {
          if (avoid && forbidden(e)) continue;
          const int u = other(e, v);
          if (dd + w[e] < d[u]) {
            d[u] = dd + w[e];
            par[u] = e;
            q.push({d[u], u});
          }
        }
      }
      int best = s;
      for (int v = 0; v < nv; ++v)
        if (d[v] > d[best] && d[v] < 1e300) best = v;
      return best;
    };
    std::vector<int> par;
    const int a = farthest(start, par);
    const int b = farthest(a, par);
    int len = 0;
    for (int x = b; par[x] >= 0; x = other(par[x], x)) {
      mark(par[x]);
      ++len;
    }
    if (len < 2) {
      // One edge does not open a surface: go on by one more edge from b.
      int pick = -1;
      for (int e : ve[b])
        if (!cutm[e] && (pick < 0 || (forbidden(pick) && !forbidden(e)))) pick = e;
      if (pick >= 0) mark(pick);
    }
  }
  return out;
}

namespace {

// A split's cut (the edges between side 0 and side 1) that is one path
// between two boundary vertices, through interior vertices, is replaced by
// the cheapest such path by w between (nearly) the same two vertices
// (Dijkstra over interior edges; a level set of a distance key zig-zags
// over the triangles, this runs straight or along creases), when it is
// cheaper, divides the chart in two and each side keeps between half and
// twice its area. Anything else (a cut of several pieces, one that touches
// the boundary on its way) stays as it is.
constexpr int kSlide = 3;
void straighten_split(const ChartMesh& c, const std::vector<double>& w, std::vector<uint8_t>& side) {
  const int nv = static_cast<int>(c.nv()), nt = static_cast<int>(c.nt());
  std::vector<int> deg(nv, 0);
  double old_cost = 0;
  int n_cut = 0;
  for (size_t e = 0; e < c.edges.size(); ++e) {
    const int t0 = c.edge_tris[e][0], t1 = c.edge_tris[e][1];
    if (t1 < 0 || side[t0] == side[t1]) continue;
    ++deg[c.edges[e][0]], ++deg[c.edges[e][1]];
    old_cost += w[e];
    ++n_cut;
  }
  if (n_cut < 2) return;
  int ends[2] = {-1, -1}, n_ends = 0;
  for (int v = 0; v < nv; ++v) {
    if (deg[v] == 0) continue;
    if (deg[v] > 2 || (deg[v] == 2 && c.on_boundary[v]) || (deg[v] == 1 && !c.on_boundary[v])) return;
    if (deg[v] == 1) {
      if (n_ends == 2) return;
      ends[n_ends++] = v;
    }
  }
  if (n_ends != 2) return;
  // Its ends may slide along the boundary by a few edges (kSlide, at most
  // a sixteenth of the loop each way): the cheapest path from a boundary
  // vertex near ends[0] to one near ends[1] over interior edges, through
  // interior vertices only.
  std::vector<uint8_t> is_source(nv, 0), is_target(nv, 0);
  for (int k = 0; k < 2; ++k) {
    const std::vector<int>* loop = nullptr;
    size_t at = 0;
    for (const auto& l : c.boundary_loops)
      for (size_t i = 0; i < l.size() && !loop; ++i)
        if (l[i] == ends[k]) loop = &l, at = i;
    if (!loop) return;
    const int L = static_cast<int>(loop->size());
    const int slide = std::min(kSlide, L / 16);
    for (int d = -slide; d <= slide; ++d) {
      const int v = (*loop)[(static_cast<int>(at) + d + L) % L];
      (k == 0 ? is_source : is_target)[v] = 1;
    }
  }
  for (int v = 0; v < nv; ++v)
    if (is_source[v] && is_target[v]) return;  // the two ends' arcs meet
  const std::vector<std::vector<int>> ve = vertex_edges(c, true);
  std::vector<double> dist(nv, 1e300);
  std::vector<int> parent(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (int v = 0; v < nv; ++v)
    if (is_source[v]) dist[v] = 0, pq.push({0, v});
  int reached = -1;
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[v]) continue;
    if (is_target[v]) {
      reached = v;  // the cheapest target: Dijkstra reaches it first
      break;
    }
    if (!is_source[v] && c.on_boundary[v]) continue;
    for (int e : ve[v]) {
      const int u = other_end(c, e, v);
      if (c.on_boundary[u] && !is_target[u]) continue;
      if (is_source[u]) continue;
      if (d + w[e] < dist[u]) {
        dist[u] = d + w[e];
        parent[u] = e;
        pq.push({dist[u], u});
      }
    }
  }
  if (reached < 0 || !(dist[reached] < old_cost * (1 - 1e-9))) return;
  std::vector<uint8_t> on_path(c.edges.size(), 0);
  for (int x = reached; parent[x] >= 0;) {
    const int e = parent[x];
    on_path[e] = 1;
    x = other_end(c, e, x);
  }
  // The two sides of the new path: the triangles joined across the other
  // edges. Component 0 holds triangle 0 (UnionFind's root is the smallest
  // index), component 1 the rest; a third one: no split in two.
  UnionFind uf(nt);
  for (size_t e = 0; e < c.edges.size(); ++e)
    if (c.edge_tris[e][1] >= 0 && !on_path[e]) uf.unite(c.edge_tris[e][0], c.edge_tris[e][1]);
  std::vector<int> comp(nt);
  int root1 = -1;
  for (int t = 0; t < nt; ++t) {
    const int r = uf.find(t);
    if (r != 0 && root1 < 0) root1 = r;
    if (r != 0 && r != root1) return;
    comp[t] = r == 0 ? 0 : 1;
  }
  if (root1 < 0) return;
  // Component 0 or 1 is the new side 0: the one most of the old side 0 is in.
  double overlap[2] = {0, 0}, old_area[2] = {0, 0}, new_area[2] = {0, 0};
  for (int t = 0; t < nt; ++t) {
    const double a = tri_area3(c, t);
    old_area[side[t]] += a;
    new_area[comp[t]] += a;
    if (side[t] == 0) overlap[comp[t]] += a;
  }
  const int zero = overlap[0] >= overlap[1] ? 0 : 1;
  for (int k = 0; k < 2; ++k) {
    const double before = old_area[k], after = new_area[k == 0 ? zero : 1 - zero];
    if (!(after >= 0.5 * before && after <= 2 * before)) return;
  }
  for (int t = 0; t < nt; ++t) side[t] = comp[t] == zero ? 0 : 1;
}

// The side of each chart triangle in a split by key[t] <= tau: tau is the
// one of nine thresholds over the middle third of the keys' range whose cut
// (the edges between the two sides) weighs least by w (cut_weights: a crease
// there is cheap), the middle on ties. Keys of 1e300 (unreached) stay above
// every threshold.
std::pair<std::vector<int>, std::vector<int>> split_at_cheapest(const ChartMesh& c, const std::vector<double>& key,
                                                                const std::vector<double>& w) {
  double lo = 1e300, hi = -1e300;
  for (double k : key)
    if (k < 1e300) lo = std::min(lo, k), hi = std::max(hi, k);
  constexpr int kSteps = 4;  // thresholds middle + s (hi - lo) / 24, |s| <= kSteps
  std::array<double, 2 * kSteps + 1> tau{}, cost{};
  const double mid = 0.5 * (lo + hi);
  for (int s = -kSteps; s <= kSteps; ++s) tau[s + kSteps] = lo < hi ? mid + s * (hi - lo) / 24 : mid;
  for (size_t e = 0; e < c.edges.size(); ++e) {
    const int t0 = c.edge_tris[e][0], t1 = c.edge_tris[e][1];
    if (t1 < 0) continue;
    const double a = std::min(key[t0], key[t1]), b = std::max(key[t0], key[t1]);
    for (size_t i = 0; i < tau.size(); ++i) cost[i] += (a <= tau[i] && tau[i] < b) ? w[e] : 0.0;
  }
  size_t best = kSteps;
  for (size_t i = 0; i < tau.size(); ++i)
    if (cost[i] < cost[best] * (1 - 1e-9)) best = i;
  std::vector<uint8_t> side(c.nt());
  for (size_t t = 0; t < c.nt(); ++t) side[t] = key[t] <= tau[best] ? 0 : 1;
  straighten_split(c, w, side);
  std::pair<std::vector<int>, std::vector<int>> out;
  for (size_t t = 0; t < c.nt(); ++t) (side[t] == 0 ? out.first : out.second).push_back(c.tri_global[t]);
  return out;
}

}  // namespace

// Straight across the layout's principal axis (of the UV vertices' 2x2
// covariance), keyed by the triangles' centroids along it.
std::pair<std::vector<int>, std::vector<int>> split_across(const ChartMesh& c, const std::vector<Vec2>& uv) {
  double mu[2] = {0, 0};
  for (const Vec2& p : uv) mu[0] += p[0], mu[1] += p[1];
  mu[0] /= static_cast<double>(uv.size()), mu[1] /= static_cast<double>(uv.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Vec2& p : uv) {
    const double dx = p[0] - mu[0], dy = p[1] - mu[1];
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double ax = std::cos(th), ay = std::sin(th);
  std::vector<double> proj(c.nt(), 0.0);
  for (size_t t = 0; t < c.nt(); ++t)
    for (int k = 0; k < 3; ++k) proj[t] += (uv[c.tris[t][k]][0] * ax + uv[c.tris[t][k]][1] * ay) / 3;
  return split_at_cheapest(c, proj, cut_weights(c));
}

std::pair<std::vector<int>, std::vector<int>> split_chart(const ChartMesh& c) {
  const int nt = static_cast<int>(c.nt());
  // Per chart edge: how much dearer a step across it is than its length
  // (1 on a flat interior edge, up to 9 / 0.7 on a folded concave one).
  const std::vector<double> w = cut_weights(c);
  std::vector<double> slow(c.edges.size(), 1.0);
  for (size_t e = 0; e < c.edges.size(); ++e) {
    const double len = std::max(norm3(sub3(c.pos[c.edges[e][0]], c.pos[c.edges[e][1]])), 1e-12);
    if (w[e] > 0) slow[e] = std::max(1.0, len / w[e]);
  }
  std::vector<Vec3> centre(nt);
  for (int t = 0; t < nt; ++t)
    for (int d = 0; d < 3; ++d)
      centre[t][d] = (c.pos[c.tris[t][0]][d] + c.pos[c.tris[t][1]][d] + c.pos[c.tris[t][2]][d]) / 3;
  auto dual_dist = [&](int s, std::vector<double>& d) {
    d.assign(nt, 1e300);
    d[s] = 0;
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    q.push({0, s});
    while (!q.empty()) {
      auto [dd, t] = q.top();
      q.pop();
      if (dd > d[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const int e = c.tri_edges[t][k];
        const auto& et = c.edge_tris[e];
        const int u = et[0] == t ? et[1] : et[0];
        if (u < 0) continue;
        const double nd = dd + norm3(sub3(centre[t], centre[u])) * slow[e];
        if (nd < d[u]) {
          d[u] = nd;
          q.push({nd, u});
        }
      }
    }
    int best = s;
    for (int t = 0; t < nt; ++t)
      if (d[t] < 1e300 && d[t] > d[best]) best = t;
    return best;
  };
  std::vector<double> da, db;
  const int a = dual_dist(0, da);
  const int b = dual_dist(a, da);
  dual_dist(b, db);
  // Keyed by da - db: 0 is the bisector; the cheapest threshold near it
  // moves the cut onto a crease where one runs close by.
  std::vector<double> key(nt);
  for (int t = 0; t < nt; ++t) key[t] = da[t] < 1e300 && db[t] < 1e300 ? da[t] - db[t] : 1e300;
  auto out = split_at_cheapest(c, key, w);
  if (out.second.empty() && out.first.size() > 1) {  // unreachable parts: split by order
    out.second.assign(out.first.begin() + out.first.size() / 2, out.first.end());
    out.first.resize(out.first.size() / 2);
  }
  return out;
}

}  // namespace seamgen::atlas_detail
