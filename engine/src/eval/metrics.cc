// UV quality metrics and the loop-induced part segmentation (metrics.h).
#include "eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "atlas/uv_overlap.h"
#include "base/error.h"
#include "mesh/vec3.h"

namespace seamgen {

namespace {

using detail::cross;
using detail::norm;
using detail::sub;

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
double signed_uv_area(const std::array<Vec2, 3>& uv) { return 0.5 * cross2(uv[0], uv[1], uv[2]); }
double dist2(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// Uniform scale taking the longest bounding-box side of the used vertices to 2.
double box_scale(const Mesh& m) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (const auto& t : m.tris)
    for (int v : t)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], m.positions[v][d]);
        hi[d] = std::max(hi[d], m.positions[v][d]);
      }
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  return ext > 0 && std::isfinite(ext) ? 2.0 / ext : 1.0;
}

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 &u = p[i], &v = p[(i + 1) % p.size()];
    a += u[0] * v[1] - u[1] * v[0];
  }
  return 0.5 * a;
}

// Andrew's monotone chain; returns the hull counter-clockwise.
std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

// Area of the smallest rectangle around a convex polygon (one of its sides
// lies on a hull edge).
double min_box_area(const std::vector<Vec2>& hull) {
  const size_t h = hull.size();
  if (h < 3) return 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < h; ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % h];
    const double dx = b[0] - a[0], dy = b[1] - a[1], l = std::hypot(dx, dy);
    if (!(l > 0)) continue;
    double lo_u = 0, hi_u = 0, hi_v = 0;
    for (const Vec2& p : hull) {
      const double u = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l;
      const double v = std::abs((p[1] - a[1]) * dx - (p[0] - a[0]) * dy) / l;
      lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u), hi_v = std::max(hi_v, v);
    }
    best = std::min(best, (hi_u - lo_u) * hi_v);
  }
  return std::isfinite(best) ? best : 0;
}

// Points at uniform arc length along a closed polyline (perimeter > 0).
std::vector<Vec2> resample_loop(const std::vector<Vec2>& q, double perimeter, int n) {
  const size_t m = q.size();
  std::vector<double> cum(m + 1, 0.0);  // arc length at q[i]; cum[m] = perimeter
  for (size_t i = 0; i < m; ++i) cum[i + 1] = cum[i] + dist2(q[i], q[(i + 1) % m]);
  std::vector<Vec2> out;
  out.reserve(n);
  size_t seg = 0;
  for (int i = 0; i < n; ++i) {
    const double s = perimeter * i / n;
    while (seg + 1 < m && cum[seg + 1] <= s) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double t = len > 0 ? std::clamp((s - cum[seg]) / len, 0.0, 1.0) : 0.0;
    const Vec2 &a = q[seg], &b = q[(seg + 1) % m];
    out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
  }
  return out;
}

// The part of triangle a (counter-clockwise) inside triangle b
// (counter-clockwise): Sutherland–Hodgman against b's three edges.
double intersection_area(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b) {
  std::vector<Vec2> poly(a.begin(), a.end()), next;
  for (int k = 0; k < 3 && !poly.empty(); ++k) {
    const Vec2 &p = b[k], &q = b[(k + 1) % 3];
    next.clear();
    for (size_t i = 0; i < poly.size(); ++i) {
      const Vec2 &c = poly[i], &d = poly[(i + 1) % poly.size()];
      const double sc = cross2(p, q, c), sd = cross2(p, q, d);
      if (sc >= 0) next.push_back(c);
      if ((sc >= 0) != (sd >= 0)) {
        const double t = sc / (sc - sd);
        next.push_back({c[0] + t * (d[0] - c[0]), c[1] + t * (d[1] - c[1])});
      }
    }
    poly.swap(next);
  }
  return poly.size() < 3 ? 0.0 : std::abs(polygon_area(poly));
}

struct UvStats {
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  double diagonal() const {
    if (!(hi[0] >= lo[0])) return 0;
    return std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  }
};

}  // namespace

int uv_charts(const Mesh& m, std::vector<int>& tri_chart, double uv_tolerance) {
  tri_chart.assign(m.num_tris(), -1);
  if (!m.has_uv) return 0;
  std::vector<uint8_t> cut(m.edges.size(), 0);
  for (int e : seam_edges_from_uv(m, uv_tolerance)) cut[e] = 1;
  std::vector<uint8_t> no_uv(m.num_tris());
  for (size_t t = 0; t < m.num_tris(); ++t) no_uv[t] = !m.tri_has_uv[t];
  return label_charts(m, cut, tri_chart, &no_uv);
}

UvMetrics compute_metrics(const Mesh& mesh, const MetricsOptions& opt) {
  if (!mesh.has_uv || mesh.tri_uv.size() != mesh.num_tris() || mesh.tri_has_uv.size() != mesh.num_tris())
    throw Error(ErrorCode::kInvalidArgument, "the mesh has no texture coordinates to evaluate");
  // A triangle with a NaN or infinite UV counts as one without UVs.
  auto finite = [](const std::array<Vec2, 3>& uv) {
    for (const Vec2& u : uv)
      if (!std::isfinite(u[0]) || !std::isfinite(u[1])) return false;
    return true;
  };
  bool all_finite = true;
  for (size_t t = 0; t < mesh.num_tris() && all_finite; ++t) all_finite = !mesh.tri_has_uv[t] || finite(mesh.tri_uv[t]);
  Mesh cleaned;
  if (!all_finite) {
    cleaned = mesh;
    for (size_t t = 0; t < cleaned.num_tris(); ++t)
      if (!finite(cleaned.tri_uv[t])) cleaned.tri_has_uv[t] = 0;
  }
  const Mesh& m = all_finite ? mesh : cleaned;
  UvMetrics r;
  const int nt = static_cast<int>(m.num_tris());
  r.triangles = nt;
  const double s = box_scale(m);

  std::vector<double> a3(nt), auv(nt, 0.0);
  UvStats uvs;
  for (int t = 0; t < nt; ++t) {
    a3[t] = triangle_area(m, t) * s * s;
    if (!m.tri_has_uv[t]) {
      ++r.faces_without_uv;
      continue;
    }
    auv[t] = signed_uv_area(m.tri_uv[t]);
    for (const Vec2& uv : m.tri_uv[t])
      for (int d = 0; d < 2; ++d) {
        uvs.lo[d] = std::min(uvs.lo[d], uv[d]);
        uvs.hi[d] = std::max(uvs.hi[d], uv[d]);
      }
  }
  const double D = uvs.diagonal();
  const double zero_area = 1e-12 * D * D;
  // Packing: the UV area of every mapped triangle (overlaps count twice)
  // against the unit square and against the UVs' bounding box.
  for (int t = 0; t < nt; ++t) r.uv_area += std::abs(auv[t]);
  r.utilisation = r.uv_area;
  const double box = (uvs.hi[0] - uvs.lo[0]) * (uvs.hi[1] - uvs.lo[1]);
  r.utilisation_bbox = box > 0 && std::isfinite(box) ? r.uv_area / box : 0;
  auto degenerate = [&](int t) { return std::abs(auv[t]) <= zero_area; };

  // --- distortion ---------------------------------------------------------
  {
    double sum3 = 0, sumuv = 0;
    int n = 0;
    for (int t = 0; t < nt; ++t)
      if (m.tri_has_uv[t]) {
        sum3 += a3[t];
        sumuv += std::abs(auv[t]);
        ++n;
      }
    const double R = sum3 > 0 ? sumuv / sum3 : 0;
    const double skip_below = n ? sum3 / n / 1e4 : 0;
    double sum_d = 0;
    int nd = 0;
    for (int t = 0; t < nt; ++t) {
      if (!m.tri_has_uv[t] || a3[t] < skip_below || a3[t] <= 0) continue;
      double d = R > 0 ? (std::abs(auv[t]) / a3[t]) / R : 0;
      d = d > 0 ? std::max(d, 1.0 / d) : 10.0;
      sum_d += std::min(d, 10.0);
      ++nd;
    }
    r.distortion = nd ? sum_d / nd : 0;

    std::vector<double> cosines;
    cosines.reserve(nt);
    for (int t = 0; t < nt; ++t) {
      if (!m.tri_has_uv[t] || degenerate(t) || a3[t] <= 0) continue;
      const auto& T = m.tris[t];
      const auto& uv = m.tri_uv[t];
      const Vec3 e1 = sub(m.positions[T[1]], m.positions[T[0]]), e2 = sub(m.positions[T[2]], m.positions[T[0]]);
      const double du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1];
      const double du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
      Vec3 pu, pv;  // columns of E·M⁻¹ (the determinant's scale cancels in cos)
      for (int d = 0; d < 3; ++d) {
        pu[d] = e1[d] * dv2 - e2[d] * dv1;
        pv[d] = -e1[d] * du2 + e2[d] * du1;
      }
      const double nu = norm(pu), nv = norm(pv);
      if (!(nu > 0 && nv > 0)) continue;
      cosines.push_back(std::min(1.0, std::abs(detail::dot(pu, pv)) / (nu * nv)));
    }
    if (!cosines.empty()) {
      std::sort(cosines.begin(), cosines.end());
      const size_t k = cosines.size();
      const double med = k % 2 ? cosines[k / 2] : 0.5 * (cosines[k / 2 - 1] + cosines[k / 2]);
      r.angle_preservation = 1.0 - med;
    }
  }

  // --- charts, seams, boundary loops --------------------------------------
  std::vector<int> chart;
  r.charts = uv_charts(m, chart, opt.uv_tolerance);
  const std::vector<int> seams = seam_edges_from_uv(m, opt.uv_tolerance);
  std::vector<uint8_t> cut(m.edges.size(), 0);
  for (int e : seams) cut[e] = 1;
  r.seam_edges = static_cast<int>(seams.size());
  for (int e : seams) r.seam_length += norm(sub(m.positions[m.edges[e][0]], m.positions[m.edges[e][1]])) * s;
  r.surface_area = std::accumulate(a3.begin(), a3.end(), 0.0);
  if (r.surface_area > 0) {
    r.seam_length_per_area = r.seam_length / r.surface_area;
    r.seam_length_per_sqrt_area = r.seam_length / std::sqrt(r.surface_area);
  }

  r.per_chart.assign(r.charts, {});
  std::vector<double> signed_sum(r.charts, 0.0);
  std::vector<std::vector<int>> chart_tris(r.charts);
  for (int t = 0; t < nt; ++t) {
    if (chart[t] < 0) continue;
    ChartMetrics& c = r.per_chart[chart[t]];
    ++c.triangles;
    c.uv_area += std::abs(auv[t]);
    c.area_3d += a3[t];
    signed_sum[chart[t]] += auv[t];
    chart_tris[chart[t]].push_back(t);
  }
  for (int t = 0; t < nt; ++t) {
    if (!m.tri_has_uv[t]) continue;
    if (degenerate(t)) {
      ++r.zero_area_uv;
      continue;
    }
    if ((auv[t] > 0) != (signed_sum[chart[t]] >= 0)) ++r.flipped;
  }

  // Boundary half-edges (t, k): edge of corners k, k+1 on the chart's border.
  auto on_border = [&](int t, int k) {
    const int e = m.tri_edges[t][k];
    return m.edge_tris[e][1] < 0 || cut[e];
  };
  auto corner_of = [&](int t, int v) {
    const auto& T = m.tris[t];
    return T[0] == v ? 0 : (T[1] == v ? 1 : 2);
  };
  std::vector<uint8_t> seen(static_cast<size_t>(nt) * 3, 0);
  std::vector<int> parent(static_cast<size_t>(nt) * 3);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  double jag_sum = 0, turn_sum = 0;
  long jag_n = 0;
  for (int c = 0; c < r.charts; ++c) {
    ChartMetrics& cm = r.per_chart[c];
    // Euler characteristic of the chart cut open along its seams: corners
    // are one vertex where they meet across an edge that is not on the border.
    std::vector<Vec2> pts;
    long E = 0, border_half = 0;
    for (int t : chart_tris[c])
      for (int k = 0; k < 3; ++k) {
        pts.push_back(m.tri_uv[t][k]);
        if (on_border(t, k)) {
          ++border_half;
          continue;
        }
        const int e = m.tri_edges[t][k];
        const int u = m.edge_tris[e][0] == t ? m.edge_tris[e][1] : m.edge_tris[e][0];
        if (t < u) ++E;
        for (int v : {m.tris[t][k], m.tris[t][(k + 1) % 3]}) unite(t * 3 + corner_of(t, v), u * 3 + corner_of(u, v));
      }
    E += border_half;
    long V = 0;
    for (int t : chart_tris[c])
      for (int k = 0; k < 3; ++k) V += find(t * 3 + k) == t * 3 + k;
    cm.euler = static_cast<int>(V - E + cm.triangles);
    const std::vector<Vec2> hull = convex_hull(pts);
    const double hull_area = hull.size() >= 3 ? std::abs(polygon_area(hull)) : 0;
    cm.convexity = hull_area > 0 ? std::min(1.0, cm.uv_area / hull_area) : 0;
    const double box_area = min_box_area(hull);
    cm.rectangularity = box_area > 0 ? std::min(1.0, cm.uv_area / box_area) : 0;

    for (int t0 : chart_tris[c])
      for (int k0 = 0; k0 < 3; ++k0) {
        if (seen[t0 * 3 + k0] || !on_border(t0, k0)) continue;
        std::vector<Vec2> loop;
        int t = t0, k = k0;
        size_t guard = 0;
        while (!seen[t * 3 + k] && guard++ < seen.size()) {
          seen[t * 3 + k] = 1;
          loop.push_back(m.tri_uv[t][k]);
          // Turn around the half-edge's end b to its next border half-edge.
          const int b = m.tris[t][(k + 1) % 3];
          int tt = t, j = (k + 1) % 3;
          for (int spin = 0; spin < nt && !on_border(tt, j); ++spin) {
            const int e = m.tri_edges[tt][j];
            tt = m.edge_tris[e][0] == tt ? m.edge_tris[e][1] : m.edge_tris[e][0];
            j = corner_of(tt, b);
          }
          t = tt;
          k = j;
        }
        ++cm.boundary_loops;
        double per = 0;
        for (size_t i = 0; i < loop.size(); ++i) per += dist2(loop[i], loop[(i + 1) % loop.size()]);
        cm.perimeter += per;
        if (per <= 0 || loop.size() < 2) continue;
        const int N = kJaggedSamples;
        const std::vector<Vec2> p = resample_loop(loop, per, N);
        const double h = per / N;
        double turning = 0;
        for (int i = 0; i < N; ++i) {
          const Vec2 &a = p[(i + N - 1) % N], &b = p[i], &cc = p[(i + 1) % N];
          const double kx = a[0] - 2 * b[0] + cc[0], ky = a[1] - 2 * b[1] + cc[1];
          jag_sum += std::hypot(kx, ky) / h;
          const double ux = b[0] - a[0], uy = b[1] - a[1], vx = cc[0] - b[0], vy = cc[1] - b[1];
          if ((ux != 0 || uy != 0) && (vx != 0 || vy != 0))
            turning += std::abs(std::atan2(ux * vy - uy * vx, ux * vx + uy * vy));
          ++jag_n;
        }
        turn_sum += turning / (2 * M_PI);
        ++r.boundary_loops;
      }
    cm.compactness = cm.perimeter > 0 ? std::min(1.0, 4 * M_PI * cm.uv_area / (cm.perimeter * cm.perimeter)) : 0;
    cm.disk = cm.euler == 1 && cm.boundary_loops == 1;
    if (!cm.disk) ++r.non_disk_charts;
    cm.comb = cm.compactness < kCombCompactness && cm.rectangularity < kStripRectangularity;
    r.comb_charts += cm.comb;
    r.compactness += cm.compactness;
    r.convexity += cm.convexity;
  }
  if (r.charts) {
    r.compactness /= r.charts;
    r.convexity /= r.charts;
    r.comb_share = static_cast<double>(r.comb_charts) / r.charts;
  }
  if (jag_n) r.jaggedness = jag_sum / jag_n;
  if (r.boundary_loops) r.boundary_turning = turn_sum / r.boundary_loops;

  // --- overlaps: the atlas check's own test (atlas/uv_overlap.h) ----------
  if (opt.overlaps && D > 0) {
    std::vector<int> ids;
    std::vector<std::array<Vec2, 3>> ccw;
    for (int t = 0; t < nt; ++t) {
      if (!m.tri_has_uv[t] || degenerate(t)) continue;
      auto uv = m.tri_uv[t];
      if (auv[t] < 0) std::swap(uv[1], uv[2]);
      ids.push_back(t);
      ccw.push_back(uv);
    }
    std::vector<std::pair<int, int>> pairs;
    atlas_detail::overlapping_pairs(ccw, kMaxOverlapPairs, &pairs);
    double total_uv = 0;
    for (double a : auv) total_uv += std::abs(a);
    std::vector<uint8_t> hit(nt, 0);
    double area = 0;
    for (const auto& [i, j] : pairs) {
      ++r.overlap_pairs;
      if (chart[ids[i]] == chart[ids[j]])
        ++r.overlap_pairs_within;
      else
        ++r.overlap_pairs_across;
      hit[ids[i]] = hit[ids[j]] = 1;
      area += intersection_area(ccw[i], ccw[j]);
    }
    r.overlapping_triangles = static_cast<int>(std::count(hit.begin(), hit.end(), 1));
    r.overlap_area = total_uv > 0 ? area / total_uv : 0;
  }
  return r;
}

PartSegmentation loop_parts(const Mesh& m, const std::vector<Chain>& chains) {
  PartSegmentation ps;
  const int nt = static_cast<int>(m.num_tris());
  std::vector<int> comp;
  const int nc = connected_components(m, comp);
  std::vector<double> area(nt);
  for (int t = 0; t < nt; ++t) area[t] = triangle_area(m, t);
  auto min_pos = [&](int t) {
    Vec3 best = m.positions[m.tris[t][0]];
    for (int v : m.tris[t])
      if (position_less(m.positions[v], best)) best = m.positions[v];
    return best;
  };
  // Rank pieces (lists of triangles) by decreasing area, then smaller position.
  struct Piece {
    double area = 0;
    Vec3 lo{INFINITY, INFINITY, INFINITY};
    std::vector<int> tris;
  };
  auto rank = [](std::vector<Piece>& pieces) {
    std::stable_sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) {
      const double tol = 1e-9 * std::max(a.area, b.area);
      if (std::abs(a.area - b.area) > tol) return a.area > b.area;
      return position_less(a.lo, b.lo);
    });
  };
  std::vector<Piece> comps(nc);
  for (int t = 0; t < nt; ++t) {
    Piece& p = comps[comp[t]];
    p.area += area[t];
    const Vec3 lo = min_pos(t);
    if (position_less(lo, p.lo)) p.lo = lo;
    p.tris.push_back(t);
  }
  rank(comps);
  ps.tri_part.assign(nt, -1);
  for (int i = 0; i < nc; ++i)
    for (int t : comps[i].tris) ps.tri_part[t] = i;
  ps.num_parts = nc;
  ps.created_by.assign(nc, -1);

  std::vector<uint8_t> barrier(m.edges.size(), 0);
  std::vector<int> piece_of(nt, -1), stack;
  for (size_t ci = 0; ci < chains.size(); ++ci) {
    const Chain& ch = chains[ci];
    if (!ch.loop) continue;
    std::vector<int> touched;
    for (size_t i = 0; i + 1 < ch.verts.size(); ++i) {
      const int e = m.find_edge(ch.verts[i], ch.verts[i + 1]);
      if (e < 0) continue;
      barrier[e] = 1;
      for (int t : m.edge_tris[e])
        if (t >= 0) touched.push_back(ps.tri_part[t]);
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (int label : touched) {
      std::vector<Piece> pieces;
      for (int s = 0; s < nt; ++s) {
        if (ps.tri_part[s] != label || piece_of[s] == static_cast<int>(ci)) continue;
        Piece p;
        piece_of[s] = static_cast<int>(ci);
        stack.assign(1, s);
        while (!stack.empty()) {
          const int t = stack.back();
          stack.pop_back();
          p.tris.push_back(t);
          p.area += area[t];
          const Vec3 lo = min_pos(t);
          if (position_less(lo, p.lo)) p.lo = lo;
          for (int e : m.tri_edges[t]) {
            if (barrier[e]) continue;
            for (int u : m.edge_tris[e])
              if (u >= 0 && ps.tri_part[u] == label && piece_of[u] != static_cast<int>(ci)) {
                piece_of[u] = static_cast<int>(ci);
                stack.push_back(u);
              }
          }
        }
        pieces.push_back(std::move(p));
      }
      if (pieces.size() < 2) continue;
      rank(pieces);
      for (size_t i = 1; i < pieces.size(); ++i) {
        for (int t : pieces[i].tris) ps.tri_part[t] = ps.num_parts;
        ps.created_by.push_back(static_cast<int>(ci));
        ++ps.num_parts;
      }
    }
  }
  return ps;
}

std::vector<int> input_face_values(const InputMesh& in, const Mesh& m, const std::vector<int>& tri_value) {
  const size_t nf = in.num_faces();
  std::vector<int> out(nf, -1);
  std::vector<uint8_t> has(nf, 0);
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const int f = m.tri_input_face[t];
    if (f >= 0 && static_cast<size_t>(f) < nf && !has[f]) {
      out[f] = tri_value[t];
      has[f] = 1;
    }
  }
  std::vector<std::vector<int>> vert_tris;
  for (size_t f = 0; f < nf; ++f) {
    if (has[f]) continue;
    if (vert_tris.empty()) {
      vert_tris.resize(m.num_vertices());
      for (size_t t = 0; t < m.num_tris(); ++t)
        for (int v : m.tris[t]) vert_tris[v].push_back(static_cast<int>(t));
    }
    std::map<int, int> votes;
    for (uint32_t c = in.face_offsets[f]; c < in.face_offsets[f + 1]; ++c) {
      const int64_t iv = in.corner_vertex[c];
      if (iv < 0 || static_cast<size_t>(iv) >= m.input_to_vertex.size()) continue;
      const int mv = m.input_to_vertex[iv];
      if (mv < 0) continue;
      for (int t : vert_tris[mv])
        if (tri_value[t] >= 0) ++votes[tri_value[t]];
    }
    int best = -1, best_n = 0;
    for (const auto& [v, n] : votes)
      if (n > best_n) {
        best = v;
        best_n = n;
      }
    out[f] = best;
  }
  return out;
}

}  // namespace seamgen
