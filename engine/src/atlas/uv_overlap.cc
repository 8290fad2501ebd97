// Overlapping UV triangles (uv_overlap.h).
#include "atlas/uv_overlap.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace seamgen::atlas_detail {

namespace {

double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

}  // namespace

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
  const double tol = kOverlapTolerance * extent;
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
  // It only tests pairs from different groups (a hub, or a triangle of no
  // hub): with one group, such as a single fanned polygon, nothing is left.
  {
    const int h0 = hub[0];
    bool one_group = h0 >= 0;
    for (size_t i = 1; i < n && one_group; ++i) one_group = hub[i] == h0;
    if (one_group) return found;
  }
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

}  // namespace seamgen::atlas_detail
