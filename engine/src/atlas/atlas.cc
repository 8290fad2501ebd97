// build_atlas: charts → disks → flattened charts → packed atlas.
#include <algorithm>
#include <map>
#include <cmath>
#include <deque>
#include <numeric>
#include <optional>
#include <sstream>

#include "atlas/atlas_internal.h"
#include "base/error.h"
#include "mesh/chart_topology.h"
#include "mesh/union_find.h"

namespace seamgen {

using namespace atlas_detail;

namespace {

struct Flat {
  std::vector<Vec2> uv;  // per chart vertex, 3D scale
  bool flipped = false;
  bool overlaps = false;
  bool tutte = false;
  bool straightened = false;  // AtlasOptions::straighten_strips
  double max_stretch = 1;
  bool ok(double limit) const { return !flipped && !overlaps && max_stretch <= limit; }
};

std::vector<std::array<Vec2, 3>> uv_tris(const ChartMesh& c, const std::vector<Vec2>& uv) {
  std::vector<std::array<Vec2, 3>> out(c.nt());
  for (size_t t = 0; t < c.nt(); ++t)
    for (int k = 0; k < 3; ++k) out[t][k] = uv[c.tris[t][k]];
  return out;
}

Flat flatten(const ChartMesh& c, const AtlasOptions& opt) {
  Flat f;
  const auto frames = local_frames(c);
  if (c.nt() == 1) {
    f.uv.assign(c.nv(), {0, 0});
    for (int k = 0; k < 3; ++k) f.uv[c.tris[0][k]] = frames[0][k];
  } else {
    const bool solved = lscm(c, frames, f.uv);
    if (!solved || count_non_positive(c, f.uv, 1e-10) > 0) {
      if (c.is_disk() && tutte(c, f.uv)) {
        f.tutte = true;
      } else if (!solved) {
        f.flipped = true;
        return f;
      }
    }
    normalise_scale(c, f.uv);
    if (count_non_positive(c, f.uv, 1e-10) == 0) arap(c, frames, opt.flatten_iterations, f.uv);
    normalise_scale(c, f.uv);
  }
  f.flipped = count_non_positive(c, f.uv, 1e-10) > 0;
  // A strip's straight layout replaces uv only flip-free (straighten_strip checks).
  if (opt.straighten_strips && !f.flipped)
    f.straightened = straighten_strip(c, frames, opt.flatten_iterations, std::max(opt.max_stretch, 1.0), f.uv);
  f.max_stretch = area_stretch(c, f.uv).max;
  if (!f.flipped) f.overlaps = overlapping_pairs(uv_tris(c, f.uv), 1) > 0;
  return f;
}

// A chart with holes keeps them when it lies flat like a panel with a
// window: every boundary loop keeps its length and the chart fills at least
// half of its convex hull (a flattened tube is a thin ring around a big hole).
bool holes_look_flat(const ChartMesh& c, const Flat& f) {
  for (const auto& loop : c.boundary_loops) {
    double l3 = 0, l2 = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      l3 += norm3(sub3(c.pos[a], c.pos[b]));
      l2 += std::hypot(f.uv[a][0] - f.uv[b][0], f.uv[a][1] - f.uv[b][1]);
    }
    if (!(l2 >= 0.8 * l3 && l2 <= 1.25 * l3)) return false;
  }
  return hull_fill(c, f.uv) >= 0.5;
}

// Connected pieces (across uncut edges) of a set of mesh triangles.
std::vector<std::vector<int>> pieces(const Mesh& mesh, const std::vector<uint8_t>& cut,
                                     const std::vector<int>& tris) {
  std::vector<std::vector<int>> out;
  // Small sets: a flood fill through a sorted membership list.
  std::vector<int> sorted = tris;
  std::sort(sorted.begin(), sorted.end());
  auto index = [&](int t) {
    auto it = std::lower_bound(sorted.begin(), sorted.end(), t);
    return it != sorted.end() && *it == t ? static_cast<int>(it - sorted.begin()) : -1;
  };
  std::vector<uint8_t> seen(sorted.size(), 0);
  for (int t0 : tris) {
    if (seen[index(t0)]) continue;
    std::vector<int> piece{t0}, stack{t0};
    seen[index(t0)] = 1;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int e = mesh.tri_edges[t][k];
        if (cut[e]) continue;
        const int u = mesh.other_tri(e, t);
        if (u < 0) continue;
        const int iu = index(u);
        if (iu < 0 || seen[iu]) continue;
        seen[iu] = 1;
        piece.push_back(u);
        stack.push_back(u);
      }
    }
    out.push_back(std::move(piece));
  }
  return out;
}

// Cuts the chart edges; a forbidden one (forbid[mesh edge]) goes to *forced.
int add_cuts(const ChartMesh& c, const std::vector<int>& chart_edges, std::vector<uint8_t>& cut,
             const std::vector<uint8_t>& forbid, std::vector<int>* forced) {
  int added = 0;
  for (int e : chart_edges) {
    const int g = c.edge_global[e];
    if (!cut[g]) {
      cut[g] = 1, ++added;
      if (forbid[g]) forced->push_back(g);
    }
  }
  return added;
}

// The seam clean-up of AtlasOptions::merge_slivers and merge_tiny on the cut
// flags: charts less compact than max_compactness or of at most max_tiny
// triangles. Returns slivers merged, tiny charts merged, seam edges removed.
struct Merged {
  int slivers = 0, tiny = 0, removed = 0;
};
Merged merge_sliver_charts(const Mesh& mesh, std::vector<uint8_t>& cut, const std::vector<uint8_t>& keep,
                           double max_compactness, int max_tiny) {
  constexpr double kPi = 3.14159265358979323846;
  const double max_curvature = kPi;
  ChartTopology topo(mesh);
  std::vector<double> len(mesh.edges.size());
  for (size_t e = 0; e < mesh.edges.size(); ++e)
    len[e] = norm3(sub3(mesh.positions[mesh.edges[e][0]], mesh.positions[mesh.edges[e][1]]));
  Merged out;
  std::vector<uint8_t> shared(mesh.edges.size(), 0);
  auto joined = [&](int e) { return !mesh.is_boundary_edge(e) && (!cut[e] || shared[e]); };
  for (int pass = 0; pass < 8; ++pass) {
    std::vector<int> label;
    const int nc = label_charts(mesh, cut, label);
    std::vector<std::vector<int>> faces(nc);
    std::vector<double> area(nc, 0.0), perim(nc, 0.0);
    for (size_t t = 0; t < mesh.num_tris(); ++t) {
      faces[label[t]].push_back(static_cast<int>(t));
      area[label[t]] += triangle_area(mesh, static_cast<int>(t));
    }
    for (size_t e = 0; e < mesh.edges.size(); ++e) {
      const int t0 = mesh.edge_tris[e][0], t1 = mesh.edge_tris[e][1];
      if (t1 < 0) {
        perim[label[t0]] += len[e];
      } else if (cut[e]) {
        perim[label[t0]] += len[e];
        perim[label[t1]] += len[e];
      }
    }
    std::vector<std::pair<double, int>> slivers;
    for (int c = 0; c < nc; ++c) {
      const double comp = perim[c] > 0 ? 4 * kPi * area[c] / (perim[c] * perim[c]) : 1.0;
      if (comp < max_compactness || static_cast<int>(faces[c].size()) <= max_tiny) slivers.push_back({comp, c});
    }
    if (slivers.empty()) break;
    std::sort(slivers.begin(), slivers.end());
    // Removable seam edges of each chart, by neighbour chart.
    std::vector<std::vector<int>> seam_of(nc);
    for (size_t e = 0; e < mesh.edges.size(); ++e) {
      const int t0 = mesh.edge_tris[e][0], t1 = mesh.edge_tris[e][1];
      if (t1 < 0 || !cut[e] || keep[e] || label[t0] == label[t1]) continue;
      seam_of[label[t0]].push_back(static_cast<int>(e));
      seam_of[label[t1]].push_back(static_cast<int>(e));
    }
    std::vector<uint8_t> touched(nc, 0);
    int merged_now = 0;
    for (const auto& [comp, c] : slivers) {
      if (touched[c]) continue;
      std::map<int, double> run;  // neighbour -> shared removable length
      for (int e : seam_of[c]) {
        const int t0 = mesh.edge_tris[e][0], t1 = mesh.edge_tris[e][1];
        const int n = label[t0] == c ? label[t1] : label[t0];
        if (!touched[n]) run[n] += len[e];
      }
      // Neighbours by shared length, longest first; the first that joins well.
      std::vector<std::pair<double, int>> order;
      for (const auto& [n, l] : run) order.push_back({-l, n});
      std::sort(order.begin(), order.end());
      const int chi_c = topo.eval(faces[c], joined).first;
      for (const auto& [neg_len, n] : order) {
        const int chi_n = topo.eval(faces[n], joined).first;
        std::vector<int> both(faces[c]);
        both.insert(both.end(), faces[n].begin(), faces[n].end());
        std::vector<int> between;
        for (int e : seam_of[c]) {
          const int t0 = mesh.edge_tris[e][0], t1 = mesh.edge_tris[e][1];
          if ((label[t0] == c && label[t1] == n) || (label[t0] == n && label[t1] == c)) between.push_back(e);
        }
        for (int e : between) shared[e] = 1;
        const auto [chi_m, curv_m] = topo.eval(both, joined);
        for (int e : between) shared[e] = 0;
        if (chi_m != 1 || chi_m < chi_c + chi_n - 1 || curv_m > max_curvature) continue;
        for (int e : between) cut[e] = 0;
        out.removed += static_cast<int>(between.size());
        touched[c] = touched[n] = 1;
        ++merged_now;
        ++(comp < max_compactness ? out.slivers : out.tiny);
        break;
      }
    }
    if (merged_now == 0) break;
  }
  return out;
}

// fn(e) for each edge not yet cut between a triangle of `a` and one with
// side[u] = 1 (the cut of splitting a chart into a and the others), each
// once, until fn returns false.
template <class Fn>
void for_each_edge_between(const Mesh& mesh, const std::vector<uint8_t>& cut, const std::vector<int>& a,
                           const std::vector<uint8_t>& side, Fn&& fn) {
  for (int t : a)
    for (int k = 0; k < 3; ++k) {
      const int e = mesh.tri_edges[t][k];
      const int u = mesh.other_tri(e, t);
      if (u >= 0 && side[u] && !cut[e] && !fn(e)) return;
    }
}

// Whether the split of a chart into a and the triangles with side[t] = 1
// would cut a forbidden edge.
bool split_cuts_forbidden(const Mesh& mesh, const std::vector<uint8_t>& cut, const std::vector<uint8_t>& forbid,
                          const std::vector<int>& a, const std::vector<uint8_t>& side) {
  bool found = false;
  for_each_edge_between(mesh, cut, a, side, [&](int e) { return !(found = forbid[e] != 0); });
  return found;
}

// The split (a, b) moved so that no forbidden edge is cut: the groups of
// triangles joined across uncut forbidden edges each go whole to the side
// that holds most of their triangles (a on ties). Returns false, leaving
// a, b and side as they were, when one group would take the whole chart.
bool regroup_across_forbidden(const Mesh& mesh, const std::vector<uint8_t>& cut, const std::vector<uint8_t>& forbid,
                              std::vector<int>& a, std::vector<int>& b, std::vector<uint8_t>& side) {
  std::vector<int> tris(a);
  tris.insert(tris.end(), b.begin(), b.end());
  std::sort(tris.begin(), tris.end());
  auto index = [&](int t) {
    const auto it = std::lower_bound(tris.begin(), tris.end(), t);
    return it != tris.end() && *it == t ? static_cast<int>(it - tris.begin()) : -1;
  };
  UnionFind uf(tris.size());
  for (size_t i = 0; i < tris.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int e = mesh.tri_edges[tris[i]][k];
      if (cut[e] || !forbid[e]) continue;
      const int u = mesh.other_tri(e, tris[i]);
      const int j = u >= 0 ? index(u) : -1;
      if (j >= 0) uf.unite(static_cast<int>(i), j);
    }
  std::vector<int> votes(tris.size(), 0);  // per root: triangles on side b minus on side a
  for (size_t i = 0; i < tris.size(); ++i) votes[uf.find(static_cast<int>(i))] += side[tris[i]] ? 1 : -1;
  std::vector<int> na, nb;
  for (size_t i = 0; i < tris.size(); ++i) (votes[uf.find(static_cast<int>(i))] > 0 ? nb : na).push_back(tris[i]);
  if (na.empty() || nb.empty()) return false;
  for (int t : na) side[t] = 0;
  for (int t : nb) side[t] = 1;
  a = std::move(na);
  b = std::move(nb);
  return true;
}

// A seam slit that the flattener left closed: both sides of a seam edge
// inside one chart within kSlitTolerance of each other at both ends. Its
// two copies of each end vertex become one (the lower chart vertex id's
// float32 UV), so the atlas and every file written from it agree that the
// edge is no seam, whatever the reader's UV tolerance (seamgen's is 1e-5).
// Returns alias[v] (v itself when kept) and fills uv with the snapped
// values, the flattened ones moved to *open; a chart where a snap would push
// a triangle under its float area floor or turn it over keeps its slits
// open (alias = identity, uv and *open untouched).
constexpr double kSlitTolerance = 1e-4;

std::vector<int> close_slits(const ChartMesh& c, std::vector<Vec2>& uv, size_t* closed, std::vector<Vec2>* open,
                             const std::vector<uint8_t>& keep) {
  std::vector<int> alias(c.nv());
  std::iota(alias.begin(), alias.end(), 0);
  std::vector<std::pair<int, int>> by_global;  // (mesh edge, chart edge) of the chart's border edges
  for (size_t e = 0; e < c.edges.size(); ++e)
    if (c.edge_tris[e][1] < 0) by_global.push_back({c.edge_global[e], static_cast<int>(e)});
  std::sort(by_global.begin(), by_global.end());
  auto find = [&](int x) {
    while (alias[x] != x) x = alias[x] = alias[alias[x]];
    return x;
  };
  auto near = [&](int a, int b) {
    return std::abs(uv[a][0] - uv[b][0]) <= kSlitTolerance && std::abs(uv[a][1] - uv[b][1]) <= kSlitTolerance;
  };
  size_t n = 0;
  for (size_t i = 0; i + 1 < by_global.size(); ++i) {
    if (by_global[i].first != by_global[i + 1].first || keep[by_global[i].first]) continue;
    const auto& e1 = c.edges[by_global[i].second];
    auto e2 = c.edges[by_global[i + 1].second];
    if (c.vert_global[e1[0]] != c.vert_global[e2[0]]) std::swap(e2[0], e2[1]);
    if (c.vert_global[e1[0]] != c.vert_global[e2[0]] || c.vert_global[e1[1]] != c.vert_global[e2[1]]) continue;
    if (!near(e1[0], e2[0]) || !near(e1[1], e2[1])) continue;
    for (int k = 0; k < 2; ++k) {
      const int a = find(e1[k]), b = find(e2[k]);
      if (a != b) alias[std::max(a, b)] = std::min(a, b);
    }
    ++n;
  }
  if (n == 0) return alias;
  std::vector<Vec2> snapped = uv;
  for (size_t v = 0; v < c.nv(); ++v) snapped[v] = uv[find(static_cast<int>(v))];
  for (const auto& t : c.tris) {
    const int a = t[0], b = t[1], d = t[2];
    if (alias[a] == a && alias[b] == b && alias[d] == d) continue;
    const double before = signed_area2(uv[a], uv[b], uv[d]);
    const double after = signed_area2(snapped[a], snapped[b], snapped[d]);
    if ((before > 0) != (after > 0) ||
        std::abs(after) < float_area2_floor(snapped[a], snapped[b], snapped[d])) {
      std::iota(alias.begin(), alias.end(), 0);
      return alias;
    }
  }
  for (size_t v = 0; v < c.nv(); ++v) alias[v] = find(static_cast<int>(v));
  *open = std::move(uv);
  uv = std::move(snapped);
  *closed += n;
  return alias;
}

struct FlatChart {
  ChartMesh c;
  std::vector<Vec2> uv;  // 3D scale
  bool straightened = false;
};

// margin 0 still keeps 16 float steps between charts, so that rounding the
// UVs to float32 cannot make touching charts overlap.
constexpr double kMarginFloor = 16.0 / (1 << 24);

struct Packing {
  double scale = 0;   // UV units per unit of chart length
  double margin = 0;  // the margin used (AtlasOptions::margin or less)
  std::vector<Placement> place;
  std::vector<std::vector<double>> angles;  // per chart: candidate rotations
  std::vector<Vec2> box;                    // per chart: its box at angles[i][0], chart units
};

// Packs the charts into [0,1]²: each chart's box at its candidate rotations
// (minimal area, most square), one scale for all, skyline; then by shape
// where that allows a larger scale: on a 128² grid up to 31 charts; from 32
// (a whole asset's many small charts, as large as a cell of 1/128) on a 256²
// grid, its scale searched up to 1.7× the rectangles' in six halvings; not
// for one chart (its most square box is the best) nor above 4,096 (its time
// grows with the charts while the cells grow as large as most of them).
constexpr size_t kFineGridCharts = 32;
constexpr int kFineGrid = 256;
constexpr double kFineMaxGain = 1.7;
constexpr int kFineIterations = 6;
constexpr size_t kShapePackMax = 4096;
Packing pack_charts(const std::vector<FlatChart>& done, const AtlasOptions& opt) {
  Packing pk;
  std::vector<std::vector<Vec2>> options(done.size());
  pk.angles.resize(done.size());
  pk.box.resize(done.size());
  std::vector<std::vector<double>>& angles = pk.angles;
  for (size_t i = 0; i < done.size(); ++i) {
    const auto hull = convex_hull(done[i].uv);
    angles[i] = candidate_rotations(hull);
    // Without turns a chart keeps the orientation of its smallest box (not
    // the tilt of its most square one).
    if (!opt.rotate_charts) angles[i].resize(1);
    for (double ang : angles[i]) {
      const double cs = std::cos(ang), sn = std::sin(ang);
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for (const Vec2& p0 : hull.size() >= 3 ? hull : done[i].uv) {
        const Vec2 p{cs * p0[0] - sn * p0[1], sn * p0[0] + cs * p0[1]};
        for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
      }
      options[i].push_back({hi[0] - lo[0], hi[1] - lo[1]});
    }
    pk.box[i] = options[i][0];
  }
  // Too many charts for the margin (each takes a margin × margin square at
  // least: 40,000 charts fill the square at 0.005): the margin is halved
  // until they fit (the caller's report says so).
  double pack_margin = std::max(opt.margin, kMarginFloor);
  double scale_rect = pack_rectangles(options, pack_margin, opt.rotate_charts, pk.place);
  while (!(scale_rect > 0) && pack_margin > kMarginFloor) {
    pack_margin = std::max(kMarginFloor, pack_margin / 2);
    scale_rect = pack_rectangles(options, pack_margin, opt.rotate_charts, pk.place);
  }
  if (!(scale_rect > 0))
    throw Error(ErrorCode::kInternal, "build_atlas: " + std::to_string(done.size()) + " charts could not be packed");
  pk.margin = pack_margin;
  pk.scale = scale_rect;
  // Packing by shape where it allows a larger scale (concave charts and
  // small ones fill the gaps boxes leave); charts at their min-area rotation.
  const size_t n = done.size();
  if (n > 1 && n <= kShapePackMax) {
    std::vector<std::vector<std::array<Vec2, 3>>> shapes(n);
    std::vector<Vec2> box(n);
    for (size_t i = 0; i < n; ++i) {
      const double cs = std::cos(angles[i][0]), sn = std::sin(angles[i][0]);
      std::vector<Vec2> p(done[i].uv.size());
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for (size_t v = 0; v < p.size(); ++v) {
        const Vec2& q = done[i].uv[v];
        p[v] = {cs * q[0] - sn * q[1], sn * q[0] + cs * q[1]};
        for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[v][d]), hi[d] = std::max(hi[d], p[v][d]);
      }
      for (Vec2& q : p) q = {q[0] - lo[0], q[1] - lo[1]};
      box[i] = {hi[0] - lo[0], hi[1] - lo[1]};
      for (const auto& t : done[i].c.tris) shapes[i].push_back({p[t[0]], p[t[1]], p[t[2]]});
    }
    std::vector<Placement> bm;
    const bool fine = n >= kFineGridCharts;
    const double s_bm = fine ? pack_bitmap(shapes, box, scale_rect, pack_margin, opt.rotate_charts, bm,
                                           kFineGrid, kFineMaxGain, kFineIterations)
                             : pack_bitmap(shapes, box, scale_rect, pack_margin, opt.rotate_charts, bm);
    if (s_bm > scale_rect) pk.scale = s_bm, pk.place = std::move(bm);
  }
  return pk;
}

// AtlasOptions::pack_splits, in rounds: while a chart spans more than
// kPackSplitMinSpan of the square, every chart at least kPackSplitSpan as
// long as the longest one is split in two across its length (split_chart:
// through creases where it can, else straight across in UV; a chart whose
// halves are not disks that flatten within the stretch bound, or whose
// split would cut a forbidden edge, stays whole), and the charts are packed
// again. A round is kept when the UV area in [0,1]² grows by kPackSplitGain
// per added chart; else its cuts are undone and the splitting stops.
constexpr double kPackSplitGain = 0.1;
constexpr double kPackSplitMinSpan = 0.9;
constexpr double kPackSplitSpan = 0.8;  // charts whose longer side is ≥ this of the longest one
void pack_splits(const Mesh& mesh, std::vector<uint8_t>& cut, const std::vector<uint8_t>& forbid,
                 const AtlasOptions& opt, double max_stretch, std::vector<FlatChart>& done, Packing& pk,
                 AtlasReport& rep) {
  const size_t nt = mesh.num_tris();
  // flatten() scales every chart to its 3D area, so the charts' UV area at
  // scale 1 is the surface area, split or not: the UV area in [0,1]² goes
  // with the packing's scale squared.
  std::vector<uint8_t> side(nt, 0);
  for (int round = 0; round < opt.pack_splits && done.size() < 256; ++round) {
    double longest = 0;
    for (const Vec2& b : pk.box) longest = std::max(longest, std::max(b[0], b[1]));
    // Only when a chart spans (nearly) the whole square at this scale.
    if (!(longest * pk.scale > kPackSplitMinSpan)) return;
    // One round's splits: each long chart split as the stretch splits do
    // (crease-weighted fronts from two far-apart triangles), or, when that
    // round does not pay, straight across its length in UV (a tube's crease
    // split runs along it and gains nothing; a smooth one's splits zig-zag).
    struct Round {
      std::vector<FlatChart> next;
      std::vector<int> added;  // mesh edges cut
      int splits = 0;
      Packing pk;
    };
    auto attempt = [&](bool across) {
      Round r;
      for (size_t i = 0; i < done.size(); ++i) {
        const Vec2& b = pk.box[i];
        if (std::max(b[0], b[1]) < kPackSplitSpan * longest || done[i].c.nt() < 2) {
          r.next.push_back(done[i]);
          continue;
        }
        // Split this chart; when a half is no flattenable disk or a forbidden
        // edge would be cut, it stays whole.
        const size_t added0 = r.added.size(), next0 = r.next.size();
        auto [a, bt] = across ? split_across(done[i].c, done[i].uv) : split_chart(done[i].c);
        bool ok = !a.empty() && !bt.empty();
        for (int t : bt) side[t] = 1;
        if (ok)
          for_each_edge_between(mesh, cut, a, side, [&](int e) {
            cut[e] = 1, r.added.push_back(e);
            return ok = !forbid[e];
          });
        for (int t : bt) side[t] = 0;
        for (const auto* half : {&a, &bt}) {
          if (!ok) break;
          if (pieces(mesh, cut, *half).size() != 1) {
            ok = false;
            break;
          }
          ChartMesh c = build_chart(mesh, cut, *half);
          Flat f;
          ok = c.is_disk() && (f = flatten(c, opt)).ok(max_stretch);
          if (ok) r.next.push_back({std::move(c), std::move(f.uv), f.straightened});
        }
        if (ok) {
          ++r.splits;
        } else {
          for (size_t k = added0; k < r.added.size(); ++k) cut[r.added[k]] = 0;
          r.added.resize(added0);
          r.next.resize(next0);
          r.next.push_back(done[i]);
        }
      }
      if (r.splits > 0) r.pk = pack_charts(r.next, opt);
      for (int e : r.added) cut[e] = 0;  // set again for the round kept
      const bool pays =
          r.splits > 0 && r.pk.scale * r.pk.scale >= pk.scale * pk.scale * (1 + kPackSplitGain * r.splits);
      return pays ? std::optional<Round>(std::move(r)) : std::nullopt;
    };
    std::optional<Round> kept = attempt(false);
    if (!kept) kept = attempt(true);
    if (!kept) return;
    Round& r = *kept;
    for (int e : r.added) cut[e] = 1;
    std::ostringstream note;
    note << r.splits << (r.splits == 1 ? " chart" : " charts") << " that spanned the square split in two by "
         << r.added.size() << " cut edges (UV area x" << r.pk.scale * r.pk.scale / (pk.scale * pk.scale) << ")";
    rep.notes.push_back(note.str());
    rep.pack_split_charts += r.splits;
    rep.added_pack_edges += static_cast<int>(r.added.size());
    done = std::move(r.next);
    pk = std::move(r.pk);
  }
}

}  // namespace

Atlas build_atlas(const Mesh& mesh, const std::vector<int>& seam_edges, const AtlasOptions& opt,
                  AtlasReport* report) {
  AtlasReport rep;
  Atlas atlas;
  const size_t nt = mesh.num_tris();
  if (nt == 0) throw Error(ErrorCode::kInvalidArgument, "build_atlas: mesh has no triangles");
  if (mesh.tri_edges.size() != nt || mesh.edge_tris.size() != mesh.edges.size())
    throw Error(ErrorCode::kInvalidArgument, "build_atlas: mesh has no connectivity (build_connectivity)");
  if (!(opt.margin >= 0 && opt.margin < 0.25))
    throw Error(ErrorCode::kInvalidArgument, "build_atlas: margin must be in [0, 0.25)");
  std::vector<uint8_t> cut(mesh.edges.size(), 0);
  for (int e : seam_edges) {
    if (e < 0 || static_cast<size_t>(e) >= mesh.edges.size())
      throw Error(ErrorCode::kInvalidArgument, "build_atlas: seam edge id " + std::to_string(e) + " out of range");
    if (!mesh.is_boundary_edge(e) && !cut[e]) cut[e] = 1, ++rep.input_seam_edges;
  }
  std::vector<uint8_t> keep(mesh.edges.size(), 0), forbid(mesh.edges.size(), 0);
  for (auto [ids, flags] : {std::pair{&opt.keep_edges, &keep}, std::pair{&opt.forbid_edges, &forbid}})
    for (int e : *ids) {
      if (e < 0 || static_cast<size_t>(e) >= mesh.edges.size())
        throw Error(ErrorCode::kInvalidArgument, "build_atlas: constraint edge id " + std::to_string(e) + " out of range");
      (*flags)[e] = 1;
    }
  const bool any_forbidden = !opt.forbid_edges.empty();
  const double max_stretch = std::max(opt.max_stretch, 1.0);
  if (opt.merge_slivers > 0 || opt.merge_tiny > 0) {
    const Merged m = merge_sliver_charts(mesh, cut, keep, opt.merge_slivers, opt.merge_tiny);
    rep.merged_slivers = m.slivers;
    rep.merged_tiny = m.tiny;
    rep.removed_seam_edges = m.removed;
    if (m.slivers || m.tiny)
      rep.notes.push_back(std::to_string(m.slivers) + " sliver or comb charts and " + std::to_string(m.tiny) +
                          " charts of at most " + std::to_string(opt.merge_tiny) +
                          " triangles joined to a neighbour (" + std::to_string(m.removed) + " seam edges removed)");
  }

  std::vector<FlatChart> done;
  struct Item {
    std::vector<int> tris;
    int id;
  };
  std::deque<Item> work;
  int next_id = 0;
  for (auto& t : charts_from_cuts(mesh, cut)) work.push_back({std::move(t), next_id++});
  auto push_pieces = [&](const std::vector<int>& tris, int id) {
    auto ps = pieces(mesh, cut, tris);
    for (size_t i = 0; i < ps.size(); ++i) work.push_front({std::move(ps[i]), i == 0 ? id : next_id++});
  };

  size_t guard = 0;
  while (!work.empty()) {
    if (++guard > 8 * nt + 64) throw Error(ErrorCode::kInternal, "build_atlas: chart repair did not converge");
    Item item = std::move(work.front());
    work.pop_front();
    ChartMesh c = build_chart(mesh, cut, item.tris);
    std::ostringstream note;
    note << "chart " << item.id << ": ";
    if (c.genus > 0 || c.closed()) {
      const size_t forced0 = rep.forced_edges.size();
      const int n = add_cuts(c, disk_cut(c, any_forbidden ? &forbid : nullptr), cut, forbid, &rep.forced_edges);
      rep.added_disk_edges += n;
      note << (c.closed() ? "closed" : "with handles") << ", genus " << c.genus << ", " << n
           << " edges cut to open it";
      if (rep.forced_edges.size() > forced0)
        note << ", " << rep.forced_edges.size() - forced0 << " of them forbidden (no other cut opens it)";
      rep.notes.push_back(note.str());
      push_pieces(item.tris, item.id);
      continue;
    }
    if (c.boundary_loops.size() > 1) {
      if (opt.keep_holes) {
        Flat f = flatten(c, opt);
        if (f.ok(max_stretch) && holes_look_flat(c, f)) {
          done.push_back({std::move(c), std::move(f.uv)});
          continue;
        }
      }
      const size_t forced0 = rep.forced_edges.size();
      const int n = add_cuts(c, disk_cut(c, any_forbidden ? &forbid : nullptr), cut, forbid, &rep.forced_edges);
      rep.added_boundary_edges += n;
      note << c.boundary_loops.size() << " boundary loops joined by " << n << " cut edges";
      if (rep.forced_edges.size() > forced0)
        note << ", " << rep.forced_edges.size() - forced0 << " of them forbidden (no other join)";
      rep.notes.push_back(note.str());
      push_pieces(item.tris, item.id);
      continue;
    }
    Flat f = flatten(c, opt);
    if (f.tutte) ++rep.tutte_fallbacks;
    if (f.ok(max_stretch) || c.nt() == 1) {
      if (f.flipped || f.overlaps) throw Error(ErrorCode::kInternal, "build_atlas: a triangle did not flatten");
      done.push_back({std::move(c), std::move(f.uv), f.straightened});
      continue;
    }
    auto [a, b] = split_chart(c);
    std::vector<uint8_t> side(nt, 0);
    for (int t : b) side[t] = 1;
    if (any_forbidden && split_cuts_forbidden(mesh, cut, forbid, a, side)) {
      // Spare the forbidden edges: triangles joined across them move to one
      // side together; when they span the chart, a chart that is only
      // stretched stays whole, and one that flips or overlaps is cut anyway.
      if (!regroup_across_forbidden(mesh, cut, forbid, a, b, side)) {
        if (!f.flipped && !f.overlaps) {
          ++rep.stretched_for_forbidden;
          note << "kept whole over the stretch bound (max stretch " << f.max_stretch
               << ") to spare forbidden edges";
          rep.notes.push_back(note.str());
          done.push_back({std::move(c), std::move(f.uv), f.straightened});
          continue;
        }
      }
    }
    int n = 0;
    size_t forced0 = rep.forced_edges.size();
    for_each_edge_between(mesh, cut, a, side, [&](int e) {
      cut[e] = 1, ++n;
      if (forbid[e]) rep.forced_edges.push_back(e);
      return true;
    });
    if (rep.forced_edges.size() > forced0)
      note << rep.forced_edges.size() - forced0 << " forbidden edges cut (the whole chart "
           << (f.flipped ? "flips" : "overlaps itself") << "); ";
    rep.added_stretch_edges += n;
    ++rep.split_charts;
    note << "split in two by " << n << " cut edges ("
         << (f.flipped ? "flipped" : f.overlaps ? "overlaps itself" : "stretch") << ", max stretch "
         << (f.flipped ? 0.0 : f.max_stretch) << ")";
    rep.notes.push_back(note.str());
    const int id = next_id++;
    push_pieces(b, id);
    push_pieces(a, item.id);
  }

  Packing pk = pack_charts(done, opt);
  if (opt.pack_splits > 0 && !(opt.uv_scale > 0)) pack_splits(mesh, cut, forbid, opt, max_stretch, done, pk, rep);
  for (const FlatChart& fc : done) rep.straightened_strips += fc.straightened;
  if (pk.margin < std::max(opt.margin, kMarginFloor)) {
    std::ostringstream note;
    note << "margin reduced from " << opt.margin << " to " << pk.margin << " to fit " << done.size() << " charts";
    rep.notes.push_back(note.str());
  }
  rep.margin_used = pk.margin;
  double scale = pk.scale;
  const std::vector<Placement>& place = pk.place;
  const std::vector<std::vector<double>>& angles = pk.angles;
  rep.max_uv_scale = scale;
  if (opt.uv_scale > 0) {
    // A fixed density: the placements found at `scale`, each chart drawn
    // smaller about its own corner (the gaps only grow).
    if (opt.uv_scale > scale * (1 + 1e-12)) {
      std::ostringstream m;
      m << "at " << opt.uv_scale << " UV units per unit of length the " << done.size()
        << " charts do not fit in the square (at most " << scale << " does): use a lower texel density or a larger texture";
      throw Error(ErrorCode::kInvalidArgument, m.str());
    }
    scale = std::min(scale, opt.uv_scale);
  }
  rep.uv_scale = scale;
  std::vector<Vec2> sizes(done.size());
  for (size_t i = 0; i < done.size(); ++i) {
    auto& uv = done[i].uv;
    const double ang = angles[i][place[i].option];
    const double cs = std::cos(ang), sn = std::sin(ang);
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (Vec2& p : uv) {
      p = {cs * p[0] - sn * p[1], sn * p[0] + cs * p[1]};
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    }
    for (Vec2& p : uv) p = {p[0] - lo[0], p[1] - lo[1]};
    sizes[i] = {hi[0] - lo[0], hi[1] - lo[1]};
  }

  atlas.tri_uv.assign(nt, {});
  atlas.tri_chart.assign(nt, -1);
  std::vector<std::array<int, 3>> corner_vid(nt);
  std::vector<std::vector<Vec2>> open_uv(done.size());  // per chart, before close_slits
  std::vector<int> open_charts;                         // charts whose slits were closed
  double weighted = 0, area3 = 0, uv_area = 0;
  for (size_t i = 0; i < done.size(); ++i) {
    const ChartMesh& c = done[i].c;
    std::vector<Vec2> uv = done[i].uv;
    const int quarter = place[i].quarter >= 0 ? place[i].quarter : place[i].turned ? 1 : 0;
    for (Vec2& p : uv) {
      const Vec2& sz = sizes[i];
      const Vec2 q = quarter == 1 ? Vec2{sz[1] - p[1], p[0]}
                     : quarter == 2 ? Vec2{sz[0] - p[0], sz[1] - p[1]}
                     : quarter == 3 ? Vec2{p[1], sz[0] - p[0]}
                                    : p;
      p = {place[i].x + q[0] * scale, place[i].y + q[1] * scale};
    }
    const FloatRepair fr = quantise_to_float(c.tris, uv);
    if (fr.bad_before || fr.overlaps_before) {
      rep.float_slivers += fr.bad_before;
      rep.float_moved_vertices += fr.moved_vertices;
      std::ostringstream note;
      note << "chart " << i << ": " << fr.bad_before << " triangles too thin for float32 UVs, "
           << fr.overlaps_before << " pairs overlapping once rounded, " << fr.moved_vertices
           << " vertices moved" << (fr.bad_after ? " (not enough)" : "");
      rep.notes.push_back(note.str());
    }
    const std::vector<int> alias = close_slits(c, uv, &rep.closed_slit_edges, &open_uv[i], keep);
    if (!open_uv[i].empty()) open_charts.push_back(static_cast<int>(i));
    const Stretch s = area_stretch(c, uv);
    rep.max_area_stretch = std::max(rep.max_area_stretch, s.max);
    weighted += s.weighted_sum, area3 += s.area;
    for (size_t t = 0; t < c.nt(); ++t) {
      const int g = c.tri_global[t];
      atlas.tri_chart[g] = static_cast<int>(i);
      for (int k = 0; k < 3; ++k) {
        atlas.tri_uv[g][k] = uv[c.tris[t][k]];
        corner_vid[g][k] = alias[c.tris[t][k]];
      }
      uv_area += 0.5 * signed_area2(atlas.tri_uv[g][0], atlas.tri_uv[g][1], atlas.tri_uv[g][2]);
    }
  }
  atlas.num_charts = static_cast<int>(done.size());
  // Validity on the float32 values themselves, with a zero-area threshold
  // above the one of `seamgen eval` (1e-12 · UV diagonal², diagonal ≤ √2).
  // Closing slits moves vertices by up to kSlitTolerance; should that make
  // the atlas fail (a triangle across the slit now overlapping another),
  // every slit is left open as flattened and the atlas checked again.
  AtlasCheck check = check_atlas(mesh, atlas, kFloatMinArea2 / 4);
  if (!open_charts.empty() && !check.valid()) {
    for (int i : open_charts) {
      const ChartMesh& c = done[i].c;
      for (size_t t = 0; t < c.nt(); ++t)
        for (int k = 0; k < 3; ++k) {
          atlas.tri_uv[c.tri_global[t]][k] = open_uv[i][c.tris[t][k]];
          corner_vid[c.tri_global[t]][k] = c.tris[t][k];
        }
    }
    rep.notes.push_back("closing " + std::to_string(rep.closed_slit_edges) +
                        " closed seam slits failed the atlas check; left open");
    rep.closed_slit_edges = 0;
    check = check_atlas(mesh, atlas, kFloatMinArea2 / 4);
  }
  // Final seams: interior edges whose two sides do not share their UVs.
  for (size_t e = 0; e < mesh.edges.size(); ++e) {
    const int t0 = mesh.edge_tris[e][0], t1 = mesh.edge_tris[e][1];
    if (t1 < 0) continue;
    bool seam = atlas.tri_chart[t0] != atlas.tri_chart[t1];
    for (int v : mesh.edges[e]) {
      if (seam) break;
      int k0 = 0, k1 = 0;
      while (mesh.tris[t0][k0] != v) ++k0;
      while (mesh.tris[t1][k1] != v) ++k1;
      seam = corner_vid[t0][k0] != corner_vid[t1][k1];
    }
    if (seam) atlas.seam_edges.push_back(static_cast<int>(e));
  }
  std::sort(rep.forced_edges.begin(), rep.forced_edges.end());
  rep.forced_edges.erase(std::unique(rep.forced_edges.begin(), rep.forced_edges.end()), rep.forced_edges.end());
  rep.charts = atlas.num_charts;
  rep.mean_area_stretch = area3 > 0 ? weighted / area3 : 1;
  rep.utilisation = uv_area;
  if (!check.valid()) throw Error(ErrorCode::kInternal, "build_atlas: invalid atlas: " + check.first_problem);
  if (report) *report = std::move(rep);
  return atlas;
}

}  // namespace seamgen
