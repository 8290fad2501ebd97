// Validity of a UV layout: flips, degenerate triangles, range, overlaps.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "atlas/atlas_internal.h"

namespace seamgen {

namespace atlas_detail {

double separation(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass ? b : a;
    const auto& q = pass ? a : b;
    const double orient = signed_area2(p[0], p[1], p[2]) >= 0 ? 1 : -1;
    for (int k = 0; k < 3; ++k) {
      const Vec2& s = p[k];
      const Vec2& e = p[(k + 1) % 3];
      const double ex = e[0] - s[0], ey = e[1] - s[1];
      const double len = std::hypot(ex, ey);
      if (!(len > 0)) continue;
      const double nx = orient * ey / len, ny = -orient * ex / len;
      double qmin = 1e300;
      for (const Vec2& v : q) qmin = std::min(qmin, (v[0] - s[0]) * nx + (v[1] - s[1]) * ny);
      best = std::max(best, qmin);
    }
  }
  return best;
}

namespace {

// Interiors disjoint: some edge line of either triangle has the other one
// (within tol) on its far side. Separating-axis theorem for convex polygons.
bool interiors_disjoint(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b, double tol) {
  return separation(a, b) >= -tol;
}

}  // namespace

// Overlapping pairs, near-linear also where many triangles meet at one
// point (a fan of thousands of slivers around a vertex: every pair's
// bounding boxes overlap there).
//  * Hubs: a UV point that is a corner of at least kHubDegree triangles.
//    Each triangle joins the hub of its corner with the most triangles. Two
//    triangles with a common corner v lie in their angular sectors at v, so
//    when the sectors are disjoint so are the interiors: a hub's members are
//    sorted by sector, and only the pairs whose sectors overlap (or touch,
//    within 1e-9 rad: neighbours across an edge) get the exact test.
//  * Everything else: a uniform grid of about n cells; each triangle is
//    entered in the cells its footprint crosses (row by row, the x-range of
//    the triangle within the row, widened by the tolerance), and a pair is
//    tested once when its footprints share a cell and the two are not
//    members of one hub: bounding boxes, then the separating-axis test.
size_t overlapping_pairs(const std::vector<std::array<Vec2, 3>>& tris, size_t max_pairs,
                         std::vector<std::pair<int, int>>* pairs) {
  const size_t n = tris.size();
  if (n < 2 || max_pairs == 0) return 0;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& t : tris)
    for (const Vec2& p : t)
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-300});
  const double tol = 1e-9 * extent;
  size_t found = 0;
  auto report = [&](int i, int j) {
    ++found;
    if (pairs) pairs->push_back({std::min(i, j), std::max(i, j)});
  };

  // --- hubs ------------------------------------------------------------------
  constexpr int kHubDegree = 16;
  std::vector<uint32_t> corner(3 * n);
  std::iota(corner.begin(), corner.end(), 0u);
  auto pt = [&](uint32_t c) -> const Vec2& { return tris[c / 3][c % 3]; };
  std::sort(corner.begin(), corner.end(), [&](uint32_t x, uint32_t y) {
    const Vec2 &a = pt(x), &b = pt(y);
    return a[0] != b[0] ? a[0] < b[0] : a[1] != b[1] ? a[1] < b[1] : x < y;
  });
  std::vector<int> point_of(3 * n), degree;
  for (size_t k = 0; k < corner.size(); ++k) {
    if (k == 0 || pt(corner[k]) != pt(corner[k - 1])) degree.push_back(0);
    point_of[corner[k]] = static_cast<int>(degree.size()) - 1;
    ++degree.back();
  }
  std::vector<int> hub(n, -1), hub_corner(n, -1);
  for (size_t i = 0; i < n; ++i) {
    int best = kHubDegree - 1;
    for (int k = 0; k < 3; ++k) {
      const int p = point_of[3 * i + k];
      if (degree[p] > best) best = degree[p], hub[i] = p, hub_corner[i] = k;
    }
  }
  {
    struct Sector {
      double start, end;
      int tri;
    };
    std::vector<int> members(n);
    std::iota(members.begin(), members.end(), 0);
    members.erase(std::remove_if(members.begin(), members.end(), [&](int i) { return hub[i] < 0; }), members.end());
    std::sort(members.begin(), members.end(), [&](int x, int y) { return hub[x] != hub[y] ? hub[x] < hub[y] : x < y; });
    std::vector<Sector> sec;
    for (size_t b = 0; b < members.size() && found < max_pairs;) {
      size_t e = b;
      while (e < members.size() && hub[members[e]] == hub[members[b]]) ++e;
      sec.clear();
      for (size_t m = b; m < e; ++m) {
        const int i = members[m], k = hub_corner[i];
        const Vec2& v = tris[i][k];
        const Vec2& p1 = tris[i][(k + 1) % 3];
        const Vec2& p2 = tris[i][(k + 2) % 3];
        double a1 = std::atan2(p1[1] - v[1], p1[0] - v[0]), a2 = std::atan2(p2[1] - v[1], p2[0] - v[0]);
        if (signed_area2(v, p1, p2) < 0) std::swap(a1, a2);  // counter-clockwise from a1 to a2
        if (a1 < 0) a1 += 2 * M_PI;
        double w = a2 - a1;
        while (w < 0) w += 2 * M_PI;
        while (w >= 2 * M_PI) w -= 2 * M_PI;
        sec.push_back({a1, a1 + w, i});
      }
      std::sort(sec.begin(), sec.end(), [](const Sector& x, const Sector& y) {
        return x.start != y.start ? x.start < y.start : x.tri < y.tri;
      });
      const size_t d = sec.size();
      constexpr double kTouch = 1e-9;
      for (size_t q = 0; q < d && found < max_pairs; ++q)
        for (size_t r = 1; r < d && found < max_pairs; ++r) {
          const Sector& o = sec[(q + r) % d];
          const double start = o.start + (q + r >= d ? 2 * M_PI : 0);
          if (start > sec[q].end + kTouch) break;  // sorted: no later sector reaches back either
          if (!interiors_disjoint(tris[sec[q].tri], tris[o.tri], tol)) report(sec[q].tri, o.tri);
        }
      b = e;
    }
  }
  if (found >= max_pairs) return found;

  // --- grid ------------------------------------------------------------------
  const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(n))), 1, 1024);
  const double cw = std::max(hi[0] - lo[0], 1e-300) / g, ch = std::max(hi[1] - lo[1], 1e-300) / g;
  auto cx = [&](double x) { return std::clamp(static_cast<int>((x - lo[0]) / cw), 0, g - 1); };
  auto cy = [&](double y) { return std::clamp(static_cast<int>((y - lo[1]) / ch), 0, g - 1); };
  std::vector<std::array<double, 4>> box(n);
  // Footprint of triangle i: for each cell row it crosses, the cell columns.
  auto footprint = [&](size_t i, auto&& visit) {
    const auto& t = tris[i];
    const int y0 = cy(box[i][1] - tol), y1 = cy(box[i][3] + tol);
    for (int y = y0; y <= y1; ++y) {
      const double b0 = y == y0 ? -1e300 : lo[1] + y * ch - tol, b1 = y == y1 ? 1e300 : lo[1] + (y + 1) * ch + tol;
      double xa = 1e300, xb = -1e300;
      for (int k = 0; k < 3; ++k) {
        const Vec2 &p = t[k], &q = t[(k + 1) % 3];
        if (p[1] >= b0 && p[1] <= b1) xa = std::min(xa, p[0]), xb = std::max(xb, p[0]);
        for (double yy : {b0, b1}) {
          if ((p[1] < yy) == (q[1] < yy) || p[1] == q[1]) continue;
          const double x = p[0] + (q[0] - p[0]) * ((yy - p[1]) / (q[1] - p[1]));
          xa = std::min(xa, x), xb = std::max(xb, x);
        }
      }
      if (xa > xb) continue;
      visit(y, cx(xa - tol), cx(xb + tol));
    }
  };
  std::vector<std::vector<int>> cells(static_cast<size_t>(g) * g);
  for (size_t i = 0; i < n; ++i) {
    double b[4] = {1e300, 1e300, -1e300, -1e300};
    for (const Vec2& p : tris[i]) {
      b[0] = std::min(b[0], p[0]), b[1] = std::min(b[1], p[1]);
      b[2] = std::max(b[2], p[0]), b[3] = std::max(b[3], p[1]);
    }
    box[i] = {b[0], b[1], b[2], b[3]};
    footprint(i, [&](int y, int x0, int x1) {
      for (int x = x0; x <= x1; ++x) cells[static_cast<size_t>(y) * g + x].push_back(static_cast<int>(i));
    });
  }
  // Members of one hub are next to each other in a cell (hub −1 first).
  for (auto& c : cells)
    std::sort(c.begin(), c.end(), [&](int x, int y) { return hub[x] != hub[y] ? hub[x] < hub[y] : x < y; });
  std::vector<int> seen(n, -1);
  for (size_t i = 0; i < n && found < max_pairs; ++i) {
    const int ii = static_cast<int>(i);
    footprint(i, [&](int y, int x0, int x1) {
      for (int x = x0; x <= x1 && found < max_pairs; ++x) {
        const std::vector<int>& c = cells[static_cast<size_t>(y) * g + x];
        // the block of i's own hub is skipped whole
        auto skip_lo = c.end(), skip_hi = c.end();
        if (hub[i] >= 0) {
          skip_lo = std::lower_bound(c.begin(), c.end(), hub[i], [&](int e, int h) { return hub[e] < h; });
          skip_hi = std::upper_bound(skip_lo, c.end(), hub[i], [&](int h, int e) { return h < hub[e]; });
        }
        for (auto it = c.begin(); it != c.end() && found < max_pairs; ++it) {
          if (it == skip_lo) {
            it = skip_hi;
            if (it == c.end()) break;
          }
          const int j = *it;
          if (j <= ii || seen[j] == ii) continue;
          seen[j] = ii;
          if (box[j][0] >= box[i][2] - tol || box[i][0] >= box[j][2] - tol || box[j][1] >= box[i][3] - tol ||
              box[i][1] >= box[j][3] - tol)
            continue;
          if (!interiors_disjoint(tris[i], tris[j], tol)) report(ii, j);
        }
      }
    });
  }
  return found;
}

// --- float32 quantisation -------------------------------------------------

double float_area2_floor(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double l = std::max({std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(c[0] - b[0], c[1] - b[1]),
                             std::hypot(a[0] - c[0], a[1] - c[1])});
  return std::max(kFloatMinArea2, kFloatMinHeight * l);
}

namespace {

Vec2 to_float(const Vec2& p) {
  return {static_cast<double>(static_cast<float>(std::clamp(p[0], 0.0, 1.0))),
          static_cast<double>(static_cast<float>(std::clamp(p[1], 0.0, 1.0)))};
}

}  // namespace

FloatRepair quantise_to_float(const std::vector<std::array<int, 3>>& tris, std::vector<Vec2>& uv) {
  FloatRepair rep;
  for (Vec2& p : uv) p = to_float(p);
  // Slack of a triangle: twice its signed area above its floor (> 0 = good).
  auto slack = [&](int t, int v, const Vec2& pv) {
    const auto& f = tris[t];
    const Vec2& a = f[0] == v ? pv : uv[f[0]];
    const Vec2& b = f[1] == v ? pv : uv[f[1]];
    const Vec2& c = f[2] == v ? pv : uv[f[2]];
    return signed_area2(a, b, c) - float_area2_floor(a, b, c);
  };
  std::vector<int> bad;
  auto find_bad = [&] {
    bad.clear();
    for (size_t t = 0; t < tris.size(); ++t)
      if (!(slack(static_cast<int>(t), -1, {}) > 0)) bad.push_back(static_cast<int>(t));
  };
  find_bad();
  rep.bad_before = bad.size();

  // Triangles around each vertex (only the vertices of bad triangles move).
  std::vector<std::vector<int>> fan;
  auto build_fans = [&] {
    if (!fan.empty()) return;
    fan.resize(uv.size());
    for (size_t t = 0; t < tris.size(); ++t)
      for (int v : tris[t]) fan[v].push_back(static_cast<int>(t));
  };
  if (!bad.empty()) build_fans();
  auto fan_min = [&](int v, const Vec2& pv) {
    double m = std::numeric_limits<double>::infinity();
    for (int t : fan[v]) m = std::min(m, slack(t, v, pv));
    return m;
  };
  // Moves of a vertex on a float grid around it: 9×9 offsets of 2^k float
  // steps (2^-24, the spacing of floats in [0.5, 1)), k = 0..14, best first
  // improvement of the worst slack over the vertex's triangles.
  const double step0 = std::ldexp(1.0, -24);
  std::vector<uint8_t> moved(uv.size(), 0);
  for (int pass = 0; pass < 64 && !bad.empty(); ++pass) {
    bool progress = false;
    for (int t : bad) {
      if (slack(t, -1, {}) > 0) continue;
      for (int v : tris[t]) {
        const double now = fan_min(v, uv[v]);
        double best = now;
        Vec2 best_p = uv[v];
        for (int k = 0; k <= 14 && !(best > 0); ++k) {
          const double s = std::ldexp(step0, k);
          for (int i = -4; i <= 4; ++i)
            for (int j = -4; j <= 4; ++j) {
              if (i == 0 && j == 0) continue;
              const Vec2 q = to_float({uv[v][0] + i * s, uv[v][1] + j * s});
              const double m = fan_min(v, q);
              if (m > best) best = m, best_p = q;
            }
        }
        if (best > now) {
          uv[v] = best_p;
          moved[v] = 1;
          progress = true;
        }
        if (slack(t, -1, {}) > 0) break;
      }
    }
    find_bad();  // a move may push a neighbour under its floor
    if (!progress) break;
  }
  rep.bad_after = bad.size();

  // Rounding can also close a gap of a few float steps where a chart's
  // boundary nearly touches itself: the vertices of each overlapping pair
  // move on the float grid to the position that best separates the pair,
  // keeping every triangle around them above its floor.
  auto tri_uv = [&](int t, int v, const Vec2& pv) {
    std::array<Vec2, 3> r;
    for (int k = 0; k < 3; ++k) r[k] = tris[t][k] == v ? pv : uv[tris[t][k]];
    return r;
  };
  std::vector<std::array<Vec2, 3>> all(tris.size());
  for (int pass = 0; pass < 16; ++pass) {
    for (size_t t = 0; t < tris.size(); ++t) all[t] = tri_uv(static_cast<int>(t), -1, {});
    std::vector<std::pair<int, int>> pairs;
    if (!overlapping_pairs(all, 64, &pairs)) break;
    build_fans();
    rep.overlaps_before += pass == 0 ? pairs.size() : 0;
    bool progress = false;
    for (const auto& [ti, tj] : pairs) {
      for (int v : {tris[ti][0], tris[ti][1], tris[ti][2], tris[tj][0], tris[tj][1], tris[tj][2]}) {
        const double now = separation(tri_uv(ti, v, uv[v]), tri_uv(tj, v, uv[v]));
        if (now > 0) break;
        double best = now;
        Vec2 best_p = uv[v];
        for (int k = 0; k <= 10 && !(best > 0); ++k) {
          const double s = std::ldexp(step0, k);
          for (int i = -4; i <= 4; ++i)
            for (int j = -4; j <= 4; ++j) {
              if (i == 0 && j == 0) continue;
              const Vec2 q = to_float({uv[v][0] + i * s, uv[v][1] + j * s});
              if (!(fan_min(v, q) > 0)) continue;
              const double sep = separation(tri_uv(ti, v, q), tri_uv(tj, v, q));
              if (sep > best) best = sep, best_p = q;
            }
        }
        if (best > now) {
          uv[v] = best_p;
          moved[v] = 1;
          progress = true;
        }
      }
    }
    if (!progress) break;
  }
  rep.moved_vertices = static_cast<size_t>(std::count(moved.begin(), moved.end(), 1));
  return rep;
}

}  // namespace atlas_detail

AtlasCheck check_atlas(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                       double min_area, size_t max_overlaps) {
  AtlasCheck c;
  auto note = [&](const std::string& s) {
    if (c.first_problem.empty()) c.first_problem = s;
  };
  if (tri_uv.size() != mesh.num_tris()) {
    ++c.wrong_size;
    note("atlas has " + std::to_string(tri_uv.size()) + " UV triangles for " +
         std::to_string(mesh.num_tris()) + " mesh triangles");
    return c;
  }
  std::vector<std::array<Vec2, 3>> good;
  good.reserve(tri_uv.size());
  for (size_t t = 0; t < tri_uv.size(); ++t) {
    const auto& u = tri_uv[t];
    bool finite = true, inside = true;
    for (const Vec2& p : u) {
      finite = finite && std::isfinite(p[0]) && std::isfinite(p[1]);
      inside = inside && p[0] >= -1e-9 && p[0] <= 1 + 1e-9 && p[1] >= -1e-9 && p[1] <= 1 + 1e-9;
    }
    if (!finite) {
      ++c.non_finite;
      note("triangle " + std::to_string(t) + ": non-finite UV");
      continue;
    }
    if (!inside) {
      ++c.outside;
      note("triangle " + std::to_string(t) + ": UV outside [0,1]²");
    }
    const double a = 0.5 * atlas_detail::signed_area2(u[0], u[1], u[2]);
    if (std::abs(a) <= min_area) {
      ++c.degenerate;
      note("triangle " + std::to_string(t) + ": zero UV area");
    } else if (a < 0) {
      ++c.flipped;
      note("triangle " + std::to_string(t) + ": flipped in UV");
    }
    good.push_back(u);
  }
  std::vector<std::pair<int, int>> pairs;
  c.overlaps = atlas_detail::overlapping_pairs(good, max_overlaps, &pairs);
  if (c.overlaps && c.non_finite == 0) {
    std::ostringstream s;
    s << "triangles " << pairs[0].first << " and " << pairs[0].second << " overlap in UV";
    note(s.str());
  }
  return c;
}

}  // namespace seamgen
