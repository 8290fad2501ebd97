// Packing: convex hull, minimal-area bounding box (rotating calipers),
// skyline packing of the boxes at one scale into [0,1]².
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>

#include "atlas/atlas_internal.h"
#include "base/error.h"

namespace seamgen::atlas_detail {

std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  size_t k = 0;
  auto turn = [](const Vec2& o, const Vec2& a, const Vec2& b) { return signed_area2(o, a, b); };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && turn(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

namespace {

// The rotation that puts the hull's bounding box, taken along one of its
// edge directions, at the lowest score(width, height), and that score;
// `fallback` and +inf when no edge has a length. (The best box under these
// scores has a side along a hull edge.) Each edge's box takes the hull's
// extremes along and across it: by scanning every point on small hulls
// (O(h²)), by rotating calipers above kCaliperHull points (O(h): the three
// extreme points only move forward around a counter-clockwise hull as the
// edge turns; a chart with a 100,000-point outline took minutes).
struct EdgeFrame {
  double angle, score;
};
constexpr size_t kCaliperHull = 64;
template <class Score>
EdgeFrame best_edge_rotation(const std::vector<Vec2>& hull, double fallback, Score score) {
  const size_t n = hull.size();
  double best = std::numeric_limits<double>::infinity(), best_angle = fallback;
  size_t far_u = 0, near_u = 0, far_v = 0;  // caliper positions (large hulls)
  bool started = false;
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % n];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (!(len > 0)) continue;
    const double cx = (b[0] - a[0]) / len, cy = (b[1] - a[1]) / len;
    auto U = [&](size_t k) { return hull[k % n][0] * cx + hull[k % n][1] * cy; };
    auto V = [&](size_t k) { return -hull[k % n][0] * cy + hull[k % n][1] * cx; };
    double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
    if (n <= kCaliperHull || !started) {
      for (size_t k = 0; k < n; ++k) {
        const double u = U(k), v = V(k);
        if (u > hi_u) hi_u = u, far_u = k;
        if (u < lo_u) lo_u = u, near_u = k;
        if (v > hi_v) hi_v = v, far_v = k;
        lo_v = std::min(lo_v, v);
      }
      started = true;
    } else {
      // Advance each caliper while the next point is further out.
      for (size_t step = 0; step < n && U(far_u + 1) >= U(far_u); ++step) far_u = (far_u + 1) % n;
      for (size_t step = 0; step < n && U(near_u + 1) <= U(near_u); ++step) near_u = (near_u + 1) % n;
      for (size_t step = 0; step < n && V(far_v + 1) >= V(far_v); ++step) far_v = (far_v + 1) % n;
      hi_u = U(far_u), lo_u = U(near_u), hi_v = V(far_v);
      lo_v = std::min(V(i), V(i + 1));  // the hull lies left of its own edge
    }
    const double sc = score(hi_u - lo_u, hi_v - lo_v);
    if (sc < best * (1 - 1e-12)) best = sc, best_angle = -std::atan2(cy, cx);
  }
  return {best_angle, best};
}

}  // namespace

double min_area_rotation(const std::vector<Vec2>& hull) {
  // The minimal box has a side along a hull edge: try each edge direction.
  const size_t n = hull.size();
  if (n < 3) {
    if (n == 2) return -std::atan2(hull[1][1] - hull[0][1], hull[1][0] - hull[0][0]);
    return 0;
  }
  return best_edge_rotation(hull, 0.0, [](double w, double h) { return w * h; }).angle;
}

std::vector<double> candidate_rotations(const std::vector<Vec2>& hull) {
  std::vector<double> out{min_area_rotation(hull)};
  const size_t n = hull.size();
  if (n < 3) return out;
  // The box closest to a square (smallest longer side): best for a chart
  // that fills most of the atlas on its own.
  const EdgeFrame square =
      best_edge_rotation(hull, out[0], [](double w, double h) { return std::max(w, h); });
  // Kept when its longer side is shorter than the min-area box's: a long
  // strip whose box does not fit along the atlas may fit tilted towards its
  // diagonal (AtlasOptions::rotate_charts = false keeps the min-area box only).
  double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
  const double c0 = std::cos(out[0]), s0 = std::sin(out[0]);
  for (const Vec2& p : hull) {
    const double u = c0 * p[0] - s0 * p[1], v = s0 * p[0] + c0 * p[1];
    lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u);
    lo_v = std::min(lo_v, v), hi_v = std::max(hi_v, v);
  }
  const double min_area_side = std::max(hi_u - lo_u, hi_v - lo_v);
  if (square.score < min_area_side * (1 - 1e-9)) out.push_back(square.angle);
  return out;
}

namespace {

struct Segment {
  double x, y, w;
};

// Skyline bottom-left packing into a strip of width W starting at x = 0 of
// rectangles sizes[r][option] × s + pad (each side). Returns the height
// used, or, once it passes `give_up`, that height at once (out then holds
// only the rectangles placed so far); out receives lower-left corners.
double skyline(const std::vector<std::vector<Vec2>>& sizes, double s, double pad, const std::vector<int>& order,
               double W, bool allow_turn, double give_up, std::vector<Placement>& out) {
  std::vector<Segment> sky{{0, 0, W}}, next, merged;
  out.assign(sizes.size(), {});
  double height = 0;
  for (int r : order) {
    double best_top = 1e300, best_x = 1e300;
    bool best_turn = false, found = false;
    int best_option = 0;
    for (size_t o = 0; o < sizes[r].size(); ++o)
      for (int turn = 0; turn < (allow_turn ? 2 : 1); ++turn) {
        const Vec2 sz{sizes[r][o][0] * s + pad, sizes[r][o][1] * s + pad};
        const double w = turn ? sz[1] : sz[0];
        const double h = turn ? sz[0] : sz[1];
        if (w > W * (1 + 1e-12)) continue;
        for (size_t i = 0; i < sky.size(); ++i) {
          const double x = sky[i].x;
          if (x + w > W * (1 + 1e-12)) break;
          // y only grows along j: stop once this position cannot win.
          double y = 0, covered = 0;
          for (size_t j = i; j < sky.size() && covered < w && !(y + h > best_top + 1e-15); ++j) {
            y = std::max(y, sky[j].y);
            covered = sky[j].x + sky[j].w - x;
          }
          const double top = y + h;
          if (top < best_top - 1e-15 || (top <= best_top + 1e-15 && x < best_x)) {
            best_top = top, best_x = x, best_turn = turn, best_option = static_cast<int>(o), found = true;
          }
        }
      }
    if (!found) return 1e300;
    const Vec2 sz{sizes[r][best_option][0] * s + pad, sizes[r][best_option][1] * s + pad};
    const double w = best_turn ? sz[1] : sz[0];
    const double y = best_top - (best_turn ? sz[0] : sz[1]);
    out[r] = {best_x, y, best_turn, best_option};
    height = std::max(height, best_top);
    if (height > give_up) return height;
    // Raise the skyline over [x0, x1).
    const double x0 = best_x, x1 = best_x + w;
    next.clear();
    for (const Segment& g : sky) {
      if (g.x + g.w <= x0) next.push_back(g);
      else if (g.x < x0) next.push_back({g.x, g.y, x0 - g.x});
    }
    next.push_back({x0, best_top, w});
    for (const Segment& g : sky) {
      if (g.x >= x1) next.push_back(g);
      else if (g.x + g.w > x1) next.push_back({x1, g.y, g.x + g.w - x1});
    }
    merged.clear();
    for (const Segment& g : next) {
      if (g.w <= 0) continue;
      if (!merged.empty() && merged.back().y == g.y) merged.back().w = g.x + g.w - merged.back().x;
      else merged.push_back(g);
    }
    sky.swap(merged);
  }
  return height;
}

}  // namespace

double pack_rectangles(const std::vector<std::vector<Vec2>>& sizes, double margin, bool allow_turn,
                       std::vector<Placement>& out) {
  const size_t n = sizes.size();
  out.assign(n, {});
  if (n == 0) return 1;
  double area = 0, longest = 0;
  for (const auto& opts : sizes) {
    area += opts[0][0] * opts[0][1];
    double shortest_side = 1e300;
    for (const Vec2& s : opts) shortest_side = std::min(shortest_side, std::max(s[0], s[1]));
    longest = std::max(longest, shortest_side);
  }
  // Each rectangle takes its size × s plus the margin on its right and top;
  // the strip [margin, 1] holds them all.
  auto fits = [&](double s, const std::vector<int>& order, std::vector<Placement>& pl) {
    const double W = 1 - margin, limit = W * (1 + 1e-12);
    return skyline(sizes, s, margin, order, W, allow_turn, limit, pl) <= limit;
  };
  // Several orders (by shorter side, by area, by longer side, by perimeter);
  // the one that allows the largest common scale wins.
  auto key = [&](int r, int k) {
    const Vec2& s = sizes[r][0];
    const double lo = std::min(s[0], s[1]), hi = std::max(s[0], s[1]);
    return k == 0 ? lo : k == 1 ? lo * hi : k == 2 ? hi : lo + hi;
  };
  double best = 0;
  std::vector<Placement> best_pl;
  for (int k = 0; k < (n > 1 ? 4 : 1); ++k) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double ka = key(a, k), kb = key(b, k);
      return ka != kb ? ka > kb : (key(a, 0) != key(b, 0) ? key(a, 0) > key(b, 0) : a < b);
    });
    double hi = (1 - margin) / std::max(1e-300, std::sqrt(area));
    hi = std::min(hi, (1 - 2 * margin) / std::max(longest, 1e-300));
    std::vector<Placement> pl;
    double lo = hi;
    int guard = 0;
    bool ok = true;
    while (!fits(lo, order, pl)) {
      lo *= 0.7;
      // At scale 0 every rectangle is its margin alone: when even that does
      // not fit (tens of thousands of charts), no scale does, in any order.
      if (++guard == 10 && !fits(0, order, pl)) return 0;
      if (guard > 200) {
        ok = false;
        break;
      }
    }
    if (!ok || (lo <= best && lo < hi)) {
      // Cannot beat the best: skip the search unless this order fits at hi.
      if (!ok || !fits(std::max(best, lo) * (1 + 1e-9), order, pl)) continue;
      lo = std::max(best, lo) * (1 + 1e-9);
    }
    if (lo < hi) {
      for (int it = 0; it < 24; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (fits(mid, order, pl)) lo = mid;
        else hi = mid;
      }
    }
    if (lo > best) {
      fits(lo, order, pl);
      best = lo;
      best_pl = pl;
    }
  }
  if (!(best > 0)) return 0;
  for (size_t i = 0; i < n; ++i)
    out[i] = {best_pl[i].x + margin, best_pl[i].y + margin, best_pl[i].turned, best_pl[i].option};
  return best;
}

namespace {

// A grid row of W × 64 cells: bit i of word i / 64 is column i.
template <int W>
using Row = std::array<uint64_t, W>;

template <int W>
bool none(const Row<W>& a) {
  uint64_t o = 0;
  for (uint64_t x : a) o |= x;
  return o == 0;
}
// Index of the lowest set bit of a non-zero row.
template <int W>
int ctz(const Row<W>& a) {
  for (int i = 0; i < W; ++i)
    if (a[i]) return 64 * i + __builtin_ctzll(a[i]);
  return 64 * W;
}
// Bits [lo, hi] set (0 <= lo <= hi < 64 W).
template <int W>
Row<W> span_bits(int lo, int hi) {
  Row<W> o{};
  for (int i = 0; i < W; ++i) {
    const int a = std::max(lo, 64 * i) - 64 * i, b = std::min(hi, 64 * i + 63) - 64 * i;
    if (a > b) continue;
    const uint64_t upto = b == 63 ? ~uint64_t{0} : (uint64_t{1} << (b + 1)) - 1;
    o[i] = upto & ~((uint64_t{1} << a) - 1);
  }
  return o;
}
// Column j of the result is column j + s of a (0 <= s).
template <int W>
Row<W> shr(const Row<W>& a, int s) {
  Row<W> o{};
  const int q = s >> 6, r = s & 63;
  for (int i = 0; i + q < W; ++i) {
    uint64_t v = a[i + q] >> r;
    if (r && i + q + 1 < W) v |= a[i + q + 1] << (64 - r);
    o[i] = v;
  }
  return o;
}
// Column j + s of the result is column j of a (0 <= s).
template <int W>
Row<W> shl(const Row<W>& a, int s) {
  Row<W> o{};
  const int q = s >> 6, r = s & 63;
  for (int i = q; i < W; ++i) {
    uint64_t v = a[i - q] << r;
    if (r && i - q - 1 >= 0) v |= a[i - q - 1] >> (64 - r);
    o[i] = v;
  }
  return o;
}

// fn(first column, length) for each run of set bits of a row, left to right.
template <int W, typename Fn>
void for_each_run(Row<W> bits, Fn fn) {
  constexpr int kCols = 64 * W;
  while (!none<W>(bits)) {
    const int i = ctz<W>(bits);
    Row<W> ones = shr<W>(bits, i);  // the run from i: ones up to its end
    for (uint64_t& x : ones) x = ~x;
    const int len = std::min(ctz<W>(ones), kCols - i);
    fn(i, len);
    const Row<W> clear = span_bits<W>(0, std::min(kCols - 1, i + len - 1));
    for (int k = 0; k < W; ++k) bits[k] &= ~clear[k];
  }
}

// pack_bitmap on a grid of W × 64 cells a side.
template <int W>
double pack_bitmap_grid(const std::vector<std::vector<std::array<Vec2, 3>>>& charts, const std::vector<Vec2>& sizes,
                        double s_lo, double margin, bool allow_turn, std::vector<Placement>& out, double max_gain,
                        int iterations) {
  constexpr int kGrid = 64 * W;
  using R = Row<W>;
  const size_t n = charts.size();
  if (n == 0) return 0;
  const double o = margin / 2, d = margin / 2, h = (1 - margin) / kGrid;
  double area = 0;
  std::vector<double> chart_area(n, 0);
  for (size_t i = 0; i < n; ++i) {
    for (const auto& t : charts[i]) chart_area[i] += 0.5 * std::abs(signed_area2(t[0], t[1], t[2]));
    area += chart_area[i];
  }
  if (!(area > 0)) return 0;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return chart_area[a] != chart_area[b] ? chart_area[a] > chart_area[b] : a < b;
  });
  // p turned q quarter turns counter-clockwise inside the chart's box (w, h).
  auto turn = [](const Vec2& p, const Vec2& sz, int q) -> Vec2 {
    switch (q & 3) {
      case 1: return {sz[1] - p[1], p[0]};
      case 2: return {sz[0] - p[0], sz[1] - p[1]};
      case 3: return {p[1], sz[0] - p[0]};
      default: return p;
    }
  };
  // The cells (columns cw, rows ch) that the chart's box at scale s, turn
  // q, takes with d on every side.
  auto extent = [&](int c, int q, double s, int& cw, int& ch) {
    const Vec2& sz = sizes[c];
    const double w = ((q & 1) ? sz[1] : sz[0]) * s + 2 * d, hh = ((q & 1) ? sz[0] : sz[1]) * s + 2 * d;
    cw = static_cast<int>(std::ceil(w / h));
    ch = static_cast<int>(std::ceil(hh / h));
  };
  // Cells within d (L∞) of the chart at scale s, turn q, its box's corner at
  // (d, d), in its extent's cw columns and ch rows (both at most kGrid): rows
  // of bits, bit i = column i.
  auto raster = [&](int c, int q, double s, int cw, int ch, std::vector<R>& rows) {
    const Vec2 sz = sizes[c];
    rows.assign(ch, R{});
    for (const auto& t0 : charts[c]) {
      std::array<Vec2, 3> t;
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for (int k = 0; k < 3; ++k) {
        const Vec2 p = turn(t0[k], sz, q);
        t[k] = {p[0] * s + d, p[1] * s + d};
        for (int e = 0; e < 2; ++e) lo[e] = std::min(lo[e], t[k][e]), hi[e] = std::max(hi[e], t[k][e]);
      }
      const int i0 = std::max(0, static_cast<int>((lo[0] - d) / h)), i1 = std::min(cw - 1, static_cast<int>((hi[0] + d) / h));
      const int j0 = std::max(0, static_cast<int>((lo[1] - d) / h)), j1 = std::min(ch - 1, static_cast<int>((hi[1] + d) / h));
      // Row j's cells are the boxes [i h - d, (i + 1) h + d] × [j h - d,
      // (j + 1) h + d]; one meets the triangle exactly when its x range meets
      // the x range of the triangle's part inside the row's slab (both are
      // convex), so each row takes one interval of cells.
      for (int j = j0; j <= j1; ++j) {
        const double y0 = j * h - d, y1 = (j + 1) * h + d;
        double xmin = 1e300, xmax = -1e300;
        for (int k = 0; k < 3; ++k) {
          const Vec2& a = t[k];
          const Vec2& b = t[(k + 1) % 3];
          if (a[1] >= y0 && a[1] <= y1) xmin = std::min(xmin, a[0]), xmax = std::max(xmax, a[0]);
          for (const double yc : {y0, y1})
            if ((a[1] < yc && b[1] > yc) || (a[1] > yc && b[1] < yc)) {
              const double x = a[0] + (b[0] - a[0]) * ((yc - a[1]) / (b[1] - a[1]));
              xmin = std::min(xmin, x), xmax = std::max(xmax, x);
            }
        }
        if (!(xmin <= xmax)) continue;
        const int lo_i = std::max(i0, static_cast<int>(std::ceil((xmin - d) / h - 1)));
        const int hi_i = std::min(i1, static_cast<int>(std::floor((xmax + d) / h)));
        if (lo_i > hi_i) continue;
        const R bits = span_bits<W>(lo_i, hi_i);
        for (int k = 0; k < W; ++k) rows[j][k] |= bits[k];
      }
    }
  };
  std::vector<Placement> pl(n);
  // A chart's rows as runs of set bits: (row, first column, length).
  struct Run {
    int r, a, len;
  };
  // A chart's runs in the order they are tested in (the result is the same
  // in any): the longest first, so that a row that cannot hold it rejects
  // the offset at once, then the others spread over the chart's rows (rows
  // in bit-reversed order, each row's runs left to right), since
  // neighbouring rows tend to fail together. `row_runs` is scratch.
  auto runs_of = [](const std::vector<R>& rows, std::vector<Run>& runs, std::vector<Run>& row_runs,
                    std::vector<int>& first) {
    const int ch = static_cast<int>(rows.size());
    row_runs.clear();
    first.assign(ch + 1, 0);
    for (int r = 0; r < ch; ++r) {
      first[r] = static_cast<int>(row_runs.size());
      for_each_run<W>(rows[r], [&](int i, int len) { row_runs.push_back({r, i, len}); });
    }
    first[ch] = static_cast<int>(row_runs.size());
    const int bits = std::bit_width(static_cast<unsigned>(std::max(1, ch - 1)));
    // Bit reversal is its own inverse: row rev(k) is the k-th in that order.
    auto rev = [bits](unsigned x) {
      unsigned y = 0;
      for (int b = 0; b < bits; ++b, x >>= 1) y = (y << 1) | (x & 1);
      return y;
    };
    runs.clear();
    for (unsigned k = 0; k < (1u << bits); ++k) {
      const unsigned r = rev(k);
      if (r >= static_cast<unsigned>(ch)) continue;
      runs.insert(runs.end(), row_runs.begin() + first[r], row_runs.begin() + first[r + 1]);
    }
    auto w = std::max_element(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.len < b.len; });
    if (w != runs.end()) std::rotate(runs.begin(), w, w + 1);
  };
  auto fits = [&](double s) {
    std::vector<R> grid(kGrid, R{}), rows, best_rows;
    // win[y][k]: bit j set when grid row y has a set bit in columns
    // [j, j + 2^k); rebuilt for the rows a placement changes.
    constexpr int kLevels = std::bit_width(static_cast<unsigned>(kGrid));  // 2^(kLevels-1) = kGrid
    std::vector<std::array<R, kLevels>> win(kGrid);
    // The longest run of free cells in each grid row: a run of a chart
    // longer than that rules the row out at once.
    std::vector<int> longest_free(kGrid, kGrid);
    auto rebuild = [&](int y) {
      R free;
      for (int i = 0; i < W; ++i) free[i] = ~grid[y][i];
      int best = 0;
      for_each_run<W>(free, [&](int, int len) { best = std::max(best, len); });
      longest_free[y] = best;
      win[y][0] = grid[y];
      for (int k = 1; k < kLevels; ++k) {
        const R sh = shr<W>(win[y][k - 1], 1 << (k - 1));
        for (int i = 0; i < W; ++i) win[y][k][i] = win[y][k - 1][i] | sh[i];
      }
    };
    for (int y = 0; y < kGrid; ++y) rebuild(y);
    // Bit j set when grid row y has a set bit in columns [j, j + len).
    auto window = [&](int y, int len) {
      int k = 0;
      while ((2 << k) <= len) ++k;
      const R& w = win[y][k];
      if (len == (1 << k)) return w;
      R o = shr<W>(w, len - (1 << k));
      for (int i = 0; i < W; ++i) o[i] |= w[i];
      return o;
    };
    std::vector<Run> runs, row_runs;
    std::vector<int> first_run;
    for (int c : order) {
      int best_top = kGrid + 1, best_x = 0, best_y = 0, best_q = 0;
      for (int q = 0; q < 4; ++q) {
        if (!allow_turn && (q & 1)) continue;
        int cw = 0, ch = 0;
        extent(c, q, s, cw, ch);
        // Too large for the grid; or its rows alone reach best_top, so it
        // cannot beat it: not drawn.
        if (cw > kGrid || ch > kGrid || ch >= best_top) continue;
        raster(c, q, s, cw, ch, rows);
        runs_of(rows, runs, row_runs, first_run);
        // Offsets x in [0, kGrid - cw]: the columns the chart may start at.
        const R valid = span_bits<W>(0, kGrid - cw);
        // The first row y (then the first x in it) where no run meets a set
        // cell: run (r, a, len) at offset x meets row y + r when that row has
        // a set bit in [a + x, a + x + len).
        for (int y = 0; y + ch <= kGrid && y + ch < best_top; ++y) {
          bool room = true;
          for (const Run& u : runs)
            if (longest_free[y + u.r] < u.len) {
              room = false;
              break;
            }
          if (!room) continue;
          R hit{};
          for (const Run& u : runs) {
            const R wv = shr<W>(window(y + u.r, u.len), u.a);
            uint64_t full = ~uint64_t{0};
            for (int i = 0; i < W; ++i) {
              hit[i] |= wv[i];
              full &= (hit[i] & valid[i]) | ~valid[i];
            }
            if (full == ~uint64_t{0}) break;
          }
          R free;
          for (int i = 0; i < W; ++i) free[i] = valid[i] & ~hit[i];
          if (none<W>(free)) continue;
          const int x = ctz<W>(free);
          best_top = y + ch, best_x = x, best_y = y, best_q = q;
          best_rows = rows;
          break;
        }
      }
      if (best_top > kGrid) return false;
      for (size_t r = 0; r < best_rows.size(); ++r) {
        const R sh = shl<W>(best_rows[r], best_x);
        for (int i = 0; i < W; ++i) grid[best_y + r][i] |= sh[i];
        rebuild(best_y + static_cast<int>(r));
      }
      pl[c] = {o + best_x * h + d, o + best_y * h + d, (best_q & 1) != 0, 0, best_q};
    }
    return true;
  };
  double lo = s_lo * 1.01;
  double hi = (1 - 2 * margin) / std::sqrt(area);
  if (max_gain > 0) hi = std::min(hi, s_lo * max_gain);
  if (!(lo < hi) || !fits(lo)) return 0;
  out = pl;
  for (int it = 0; it < iterations; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (fits(mid)) lo = mid, out = pl;
    else hi = mid;
  }
  return lo;
}

}  // namespace

double pack_bitmap(const std::vector<std::vector<std::array<Vec2, 3>>>& charts, const std::vector<Vec2>& sizes,
                   double s_lo, double margin, bool allow_turn, std::vector<Placement>& out, int cells,
                   double max_gain, int iterations) {
  switch (cells) {
    case 128: return pack_bitmap_grid<2>(charts, sizes, s_lo, margin, allow_turn, out, max_gain, iterations);
    case 256: return pack_bitmap_grid<4>(charts, sizes, s_lo, margin, allow_turn, out, max_gain, iterations);
    case 512: return pack_bitmap_grid<8>(charts, sizes, s_lo, margin, allow_turn, out, max_gain, iterations);
    default: throw Error(ErrorCode::kInternal, "pack_bitmap: grid of " + std::to_string(cells) + " cells");
  }
}

}  // namespace seamgen::atlas_detail
