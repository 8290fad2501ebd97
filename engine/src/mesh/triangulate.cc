// triangulate_polygon (triangulate.h).
#include "mesh/triangulate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "mesh/vec3.h"

namespace seamgen {

namespace {

using detail::cross;
using detail::dot;
using detail::norm;
using detail::sub;

struct P2 {
  double x, y;
};

double orient(const P2& a, const P2& b, const P2& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }
double dist2(const P2& a, const P2& b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }

}  // namespace

std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<Vec3>& P) {
  const size_t n = P.size();
  std::vector<std::array<uint32_t, 3>> out;
  if (n < 3) return out;
  out.reserve(n - 2);
  auto fan = [&] {
    for (uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
    return out;
  };
  if (n == 3 || n > kMaxEarClipCorners) return fan();

  // Best-fit plane: Newell's normal; (u, v, N) right-handed, so the polygon
  // runs counter-clockwise (positive area) in (u, v).
  Vec3 N = {0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = P[i];
    const Vec3& b = P[(i + 1) % n];
    N[0] += (a[1] - b[1]) * (a[2] + b[2]);
    N[1] += (a[2] - b[2]) * (a[0] + b[0]);
    N[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const double len = norm(N);
  if (!(len > 0)) return fan();  // no area at all: nothing to choose
  N = {N[0] / len, N[1] / len, N[2] / len};
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (std::abs(N[d]) < std::abs(N[axis])) axis = d;
  Vec3 e = {0, 0, 0};
  e[axis] = 1;
  Vec3 u = cross(N, e);
  const double ul = norm(u);
  u = {u[0] / ul, u[1] / ul, u[2] / ul};
  const Vec3 v = cross(N, u);
  std::vector<P2> q(n);
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 d = sub(P[i], P[0]);
    q[i] = {dot(d, u), dot(d, v)};
    lo_x = std::min(lo_x, q[i].x), hi_x = std::max(hi_x, q[i].x);
    lo_y = std::min(lo_y, q[i].y), hi_y = std::max(hi_y, q[i].y);
  }
  const double scale2 = (hi_x - lo_x) * (hi_x - lo_x) + (hi_y - lo_y) * (hi_y - lo_y);
  const double eps = 1e-12 * scale2;

  // Strictly convex: the fan is exact (and the triangles stay what they were).
  bool convex = true;
  for (size_t i = 0; i < n && convex; ++i)
    convex = orient(q[(i + n - 1) % n], q[i], q[(i + 1) % n]) > eps;
  if (convex) return fan();

  // Ear clipping over a circular list.
  std::vector<uint32_t> prev(n), next(n);
  for (uint32_t i = 0; i < n; ++i) {
    prev[i] = static_cast<uint32_t>((i + n - 1) % n);
    next[i] = static_cast<uint32_t>((i + 1) % n);
  }
  auto corner_orient = [&](uint32_t i) { return orient(q[prev[i]], q[i], q[next[i]]); };
  uint32_t start = 0;
  for (size_t remaining = n; remaining > 3; --remaining) {
    int64_t best = -1;
    double best_quality = -std::numeric_limits<double>::infinity();
    int64_t fallback = -1;
    double fallback_orient = -std::numeric_limits<double>::infinity();
    uint32_t i = start;
    for (size_t k = 0; k < remaining; ++k, i = next[i]) {
      const uint32_t a = prev[i], c = next[i];
      const double o = corner_orient(i);
      if (o > fallback_orient) fallback_orient = o, fallback = i;
      if (o <= eps) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (uint32_t j = next[c]; j != a && empty; j = next[j]) {
        if (corner_orient(j) > eps) continue;  // only reflex or flat corners can lie inside
        const P2& x = q[j];
        if ((x.x == q[a].x && x.y == q[a].y) || (x.x == q[i].x && x.y == q[i].y) || (x.x == q[c].x && x.y == q[c].y))
          continue;  // a repeated corner on the ear's own corner
        empty = !(orient(q[a], q[i], x) > -eps && orient(q[i], q[c], x) > -eps && orient(q[c], q[a], x) > -eps);
      }
      if (!empty) continue;
      // Shape: twice the area over the sum of squared sides (largest for
      // an equilateral triangle), so thin slivers are cut last.
      const double quality = o / (dist2(q[a], q[i]) + dist2(q[i], q[c]) + dist2(q[c], q[a]));
      if (quality > best_quality) best_quality = quality, best = i;
    }
    // No ear (self-intersecting or degenerate polygon): cut the most convex
    // corner anyway, so every polygon gets its n - 2 triangles.
    const uint32_t cut = static_cast<uint32_t>(best >= 0 ? best : fallback);
    out.push_back({prev[cut], cut, next[cut]});
    next[prev[cut]] = next[cut];
    prev[next[cut]] = prev[cut];
    start = next[cut];
  }
  out.push_back({prev[start], start, next[start]});
  return out;
}

}  // namespace seamgen
