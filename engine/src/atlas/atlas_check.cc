// Validity of a UV layout: flips, degenerate triangles, range, overlaps.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "atlas/atlas_internal.h"

namespace seamgen {

namespace atlas_detail {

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
