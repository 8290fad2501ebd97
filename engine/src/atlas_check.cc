// Validity of a UV layout: flips, degenerate triangles, range, overlaps.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "atlas_internal.h"

namespace seamgen {

namespace atlas_detail {

namespace {

// Interiors disjoint: some edge line of either triangle has the other one
// (within tol) on its far side. Separating-axis theorem for convex polygons.
bool interiors_disjoint(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b, double tol) {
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
      // Outward normal of p's edge k (p on the inner side).
      const double nx = orient * ey / len, ny = -orient * ex / len;
      double qmin = 1e300;
      for (const Vec2& v : q) qmin = std::min(qmin, (v[0] - s[0]) * nx + (v[1] - s[1]) * ny);
      if (qmin >= -tol) return true;
    }
  }
  return false;
}

}  // namespace

size_t overlapping_pairs(const std::vector<std::array<Vec2, 3>>& tris, size_t max_pairs,
                         std::vector<std::pair<int, int>>* pairs) {
  const size_t n = tris.size();
  if (n < 2) return 0;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& t : tris)
    for (const Vec2& p : t)
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-300});
  const double tol = 1e-9 * extent;
  // Uniform grid of about n cells over the bounding box.
  const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(n))), 1, 1024);
  const double cw = std::max(hi[0] - lo[0], 1e-300) / g, ch = std::max(hi[1] - lo[1], 1e-300) / g;
  std::vector<std::vector<int>> cells(static_cast<size_t>(g) * g);
  std::vector<std::array<int, 4>> span(n);
  std::vector<std::array<double, 4>> box(n);
  for (size_t i = 0; i < n; ++i) {
    double b[4] = {1e300, 1e300, -1e300, -1e300};
    for (const Vec2& p : tris[i]) {
      b[0] = std::min(b[0], p[0]), b[1] = std::min(b[1], p[1]);
      b[2] = std::max(b[2], p[0]), b[3] = std::max(b[3], p[1]);
    }
    box[i] = {b[0], b[1], b[2], b[3]};
    auto cx = [&](double x) { return std::clamp(static_cast<int>((x - lo[0]) / cw), 0, g - 1); };
    auto cy = [&](double y) { return std::clamp(static_cast<int>((y - lo[1]) / ch), 0, g - 1); };
    span[i] = {cx(b[0]), cy(b[1]), cx(b[2]), cy(b[3])};
    for (int y = span[i][1]; y <= span[i][3]; ++y)
      for (int x = span[i][0]; x <= span[i][2]; ++x) cells[static_cast<size_t>(y) * g + x].push_back(static_cast<int>(i));
  }
  size_t found = 0;
  for (size_t i = 0; i < n && found < max_pairs; ++i) {
    for (int y = span[i][1]; y <= span[i][3] && found < max_pairs; ++y)
      for (int x = span[i][0]; x <= span[i][2] && found < max_pairs; ++x)
        for (int j : cells[static_cast<size_t>(y) * g + x]) {
          if (j <= static_cast<int>(i)) continue;
          // Test each pair once: in the first cell both share.
          const int fx = std::max(span[i][0], span[j][0]), fy = std::max(span[i][1], span[j][1]);
          if (fx != x || fy != y) continue;
          if (box[j][0] >= box[i][2] - tol || box[i][0] >= box[j][2] - tol ||
              box[j][1] >= box[i][3] - tol || box[i][1] >= box[j][3] - tol)
            continue;
          if (interiors_disjoint(tris[i], tris[j], tol)) continue;
          ++found;
          if (pairs) pairs->push_back({static_cast<int>(i), j});
          if (found >= max_pairs) break;
        }
  }
  return found;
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
