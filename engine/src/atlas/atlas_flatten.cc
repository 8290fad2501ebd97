// Flattening a disk chart: LSCM, Tutte, ARAP with a flip-free line search,
// and the distortion measures.
#include <algorithm>
#include <limits>

#include "atlas/atlas_internal.h"
#include "atlas/spd_solver.h"

namespace seamgen::atlas_detail {

double tri_area3(const ChartMesh& c, int t) {
  const auto& f = c.tris[t];
  return 0.5 * norm3(cross3(sub3(c.pos[f[1]], c.pos[f[0]]), sub3(c.pos[f[2]], c.pos[f[0]])));
}

namespace {

using Trip = SpdSolver::Trip;

// Two boundary vertices far apart in 3D (two sweeps of farthest point).
std::pair<int, int> far_pair(const ChartMesh& c) {
  std::vector<int> cand;
  for (const auto& loop : c.boundary_loops) cand.insert(cand.end(), loop.begin(), loop.end());
  if (cand.size() < 2) {
    cand.resize(c.nv());
    for (size_t i = 0; i < c.nv(); ++i) cand[i] = static_cast<int>(i);
  }
  auto farthest = [&](int s) {
    int best = cand[0];
    double bd = -1;
    for (int v : cand) {
      const Vec3 d = sub3(c.pos[v], c.pos[s]);
      const double dd = dot3(d, d);
      if (dd > bd) bd = dd, best = v;
    }
    return best;
  };
  const int a = farthest(cand[0]);
  int b = farthest(a);
  if (b == a) b = cand[0] == a ? cand[1] : cand[0];
  return {a, b};
}

// Smallest α in (0, ∞) with p(α) = qa α² + qb α + qc = 0 (qc > 0); ∞ if none.
double first_root(double qa, double qb, double qc) {
  const double inf = std::numeric_limits<double>::infinity();
  const double scale = std::abs(qa) + std::abs(qb) + std::abs(qc);
  if (std::abs(qa) <= 1e-14 * scale) {
    return qb < 0 ? -qc / qb : inf;
  }
  const double disc = qb * qb - 4 * qa * qc;
  if (disc < 0) return inf;
  const double sq = std::sqrt(disc);
  const double q = -0.5 * (qb + (qb >= 0 ? sq : -sq));
  double r1 = q / qa, r2 = q != 0 ? qc / q : inf;
  double best = inf;
  for (double r : {r1, r2})
    if (r > 0 && r < best) best = r;
  return best;
}

}  // namespace

std::vector<std::array<Vec2, 3>> local_frames(const ChartMesh& c) {
  std::vector<std::array<Vec2, 3>> q(c.nt());
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& f = c.tris[t];
    const Vec3 e1 = sub3(c.pos[f[1]], c.pos[f[0]]), e2 = sub3(c.pos[f[2]], c.pos[f[0]]);
    const double l1 = norm3(e1);
    const Vec3 x = l1 > 0 ? Vec3{e1[0] / l1, e1[1] / l1, e1[2] / l1} : Vec3{1, 0, 0};
    const Vec3 n = cross3(e1, e2);
    Vec3 y = cross3(n, x);
    const double ly = norm3(y);
    if (ly > 0) y = {y[0] / ly, y[1] / ly, y[2] / ly};
    q[t] = {Vec2{0, 0}, Vec2{l1, 0}, Vec2{dot3(e2, x), dot3(e2, y)}};
  }
  return q;
}

bool lscm(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames,
          std::vector<Vec2>& uv) {
  const int nv = static_cast<int>(c.nv());
  const auto [pa, pb] = far_pair(c);
  const double d = std::max(norm3(sub3(c.pos[pa], c.pos[pb])), 1e-12);
  // Unknowns: u_j at j, v_j at nv + j; the pins' four values are fixed.
  std::vector<double> fixed(2 * nv, 0);
  std::vector<int> free_id(2 * nv, -1);
  fixed[pb] = d;
  int nf = 0;
  for (int j = 0; j < 2 * nv; ++j) {
    const int v = j % nv;
    if (v != pa && v != pb) free_id[j] = nf++;
  }
  std::vector<Trip> trips;
  trips.reserve(c.nt() * 72);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nf);
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& q = frames[t];
    const double a2 = std::abs(cross2({q[1][0] - q[0][0], q[1][1] - q[0][1]}, {q[2][0] - q[0][0], q[2][1] - q[0][1]}));
    if (!(a2 > 0)) continue;
    const double s = 1 / std::sqrt(a2);
    // Residual Σ_j W_j (u_j + i v_j), W_j = q_{j+2} - q_{j+1}: zero exactly
    // for orientation-preserving similarities.
    int col[6];
    double re[6], im[6];
    for (int j = 0; j < 3; ++j) {
      const Vec2& p1 = q[(j + 1) % 3];
      const Vec2& p2 = q[(j + 2) % 3];
      const double wr = (p2[0] - p1[0]) * s, wi = (p2[1] - p1[1]) * s;
      const int v = c.tris[t][j];
      col[j] = v, col[3 + j] = nv + v;
      re[j] = wr, re[3 + j] = -wi;  // real part: wr u - wi v
      im[j] = wi, im[3 + j] = wr;   // imaginary part: wi u + wr v
    }
    for (const double* row : {re, im})
      for (int a = 0; a < 6; ++a) {
        const int fa = free_id[col[a]];
        if (fa < 0) continue;
        for (int b = 0; b < 6; ++b) {
          const int fb = free_id[col[b]];
          if (fb >= 0)
            trips.emplace_back(fa, fb, row[a] * row[b]);
          else
            rhs[fa] -= row[a] * row[b] * fixed[col[b]];
        }
      }
  }
  SpdSolver solver;
  Eigen::MatrixXd x;
  if (!solver.compute(nf, trips) || !solver.solve(rhs, x) || !x.allFinite()) return false;
  uv.assign(nv, {0, 0});
  for (int j = 0; j < 2 * nv; ++j) {
    const double val = free_id[j] >= 0 ? x(free_id[j], 0) : fixed[j];
    uv[j % nv][j / nv] = val;
  }
  return true;
}

bool tutte(const ChartMesh& c, std::vector<Vec2>& uv) {
  if (c.boundary_loops.size() != 1) return false;
  const int nv = static_cast<int>(c.nv());
  const auto& loop = c.boundary_loops[0];
  uv.assign(nv, {0, 0});
  std::vector<double> arc(loop.size() + 1, 0);
  for (size_t i = 0; i < loop.size(); ++i)
    arc[i + 1] = arc[i] + std::max(norm3(sub3(c.pos[loop[(i + 1) % loop.size()]], c.pos[loop[i]])), 1e-12);
  const double total = arc.back();
  const double r = total / (2 * M_PI);
  for (size_t i = 0; i < loop.size(); ++i) {
    const double a = 2 * M_PI * arc[i] / total;
    uv[loop[i]] = {r * std::cos(a), r * std::sin(a)};
  }
  return tutte_interior(c, uv);
}

bool tutte_interior(const ChartMesh& c, std::vector<Vec2>& uv) {
  const int nv = static_cast<int>(c.nv());
  std::vector<int> id(nv, -1);
  int n = 0;
  for (int v = 0; v < nv; ++v)
    if (!c.on_boundary[v]) id[v] = n++;
  if (n == 0) return true;
  std::vector<Trip> trips;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);
  for (const auto& e : c.edges) {
    for (int s = 0; s < 2; ++s) {
      const int a = e[s], b = e[1 - s];
      if (id[a] < 0) continue;
      trips.emplace_back(id[a], id[a], 1.0);
      if (id[b] >= 0)
        trips.emplace_back(id[a], id[b], -1.0);
      else
        rhs(id[a], 0) += uv[b][0], rhs(id[a], 1) += uv[b][1];
    }
  }
  SpdSolver solver;
  Eigen::MatrixXd x;
  if (!solver.compute(n, trips) || !solver.solve(rhs, x) || !x.allFinite()) return false;
  for (int v = 0; v < nv; ++v)
    if (id[v] >= 0) uv[v] = {x(id[v], 0), x(id[v], 1)};
  return true;
}

void normalise_scale(const ChartMesh& c, std::vector<Vec2>& uv) {
  double a3 = 0, a2 = 0;
  for (size_t t = 0; t < c.nt(); ++t) {
    a3 += tri_area3(c, static_cast<int>(t));
    const auto& f = c.tris[t];
    a2 += 0.5 * std::abs(signed_area2(uv[f[0]], uv[f[1]], uv[f[2]]));
  }
  if (!(a2 > 0) || !(a3 > 0)) return;
  const double s = std::sqrt(a3 / a2);
  Vec2 lo = uv[0];
  for (const Vec2& p : uv) lo = {std::min(lo[0], p[0]), std::min(lo[1], p[1])};
  for (Vec2& p : uv) p = {(p[0] - lo[0]) * s, (p[1] - lo[1]) * s};
}

size_t count_non_positive(const ChartMesh& c, const std::vector<Vec2>& uv, double rel_eps) {
  size_t bad = 0;
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& f = c.tris[t];
    const double a = 0.5 * signed_area2(uv[f[0]], uv[f[1]], uv[f[2]]);
    if (!(a > rel_eps * tri_area3(c, static_cast<int>(t)))) ++bad;
  }
  return bad;
}

Stretch area_stretch(const ChartMesh& c, const std::vector<Vec2>& uv) {
  double a3 = 0, a2 = 0;
  std::vector<double> r3(c.nt()), r2(c.nt());
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& f = c.tris[t];
    r3[t] = tri_area3(c, static_cast<int>(t));
    r2[t] = 0.5 * signed_area2(uv[f[0]], uv[f[1]], uv[f[2]]);
    a3 += r3[t], a2 += r2[t];
  }
  Stretch s;
  s.area = a3;
  const double ratio = a2 / a3;
  for (size_t t = 0; t < c.nt(); ++t) {
    double st = r2[t] > 0 ? (r2[t] / r3[t]) / ratio : std::numeric_limits<double>::infinity();
    if (st < 1) st = 1 / st;
    if (!std::isfinite(st)) st = 1e30;
    s.max = std::max(s.max, st);
    s.weighted_sum += st * r3[t];
  }
  return s;
}

void arap(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames, int iterations,
          std::vector<Vec2>& uv, const std::vector<std::array<uint8_t, 2>>* fixed) {
  const int nv = static_cast<int>(c.nv()), nt = static_cast<int>(c.nt());
  if (iterations <= 0 || nt == 0) return;
  // Per triangle: area and gradient vectors g_j (J_row = Σ_j x_j g_j).
  std::vector<double> area(nt);
  std::vector<std::array<Vec2, 3>> g(nt);
  std::vector<double> floor_area(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& q = frames[t];
    const double det = q[1][0] * q[2][1] - q[2][0] * q[1][1];
    area[t] = 0.5 * std::abs(det);
    if (!(std::abs(det) > 0)) {
      g[t] = {Vec2{0, 0}, Vec2{0, 0}, Vec2{0, 0}};
      continue;
    }
    // D = inv([[q1x, q2x], [q1y, q2y]]); J = [x1-x0, x2-x0] · D.
    const double d00 = q[2][1] / det, d01 = -q[2][0] / det;
    const double d10 = -q[1][1] / det, d11 = q[1][0] / det;
    g[t][1] = {d00, d01};
    g[t][2] = {d10, d11};
    g[t][0] = {-(d00 + d10), -(d01 + d11)};
  }
  // Unknowns per coordinate: the vertices not fixed in it (by default all
  // but vertex 0, which only fixes the translation).
  std::array<std::vector<int>, 2> id;
  std::array<int, 2> n{0, 0};
  for (int d = 0; d < 2; ++d) {
    id[d].assign(nv, -1);
    for (int v = 0; v < nv; ++v)
      if (!(fixed ? (*fixed)[v][d] != 0 : v == 0)) id[d][v] = n[d]++;
  }
  const bool same = id[0] == id[1];
  if (n[0] + n[1] == 0) return;
  // Cotangent Laplacian Σ A g_j·g_k over each coordinate's unknowns.
  std::array<SpdSolver, 2> solver;
  for (int d = 0; d < (same ? 1 : 2); ++d) {
    if (n[d] == 0) continue;
    std::vector<Trip> trips;
    trips.reserve(nt * 9);
    for (int t = 0; t < nt; ++t)
      for (int j = 0; j < 3; ++j) {
        const int a = id[d][c.tris[t][j]];
        if (a < 0) continue;
        for (int k = 0; k < 3; ++k) {
          const int b = id[d][c.tris[t][k]];
          if (b < 0) continue;
          trips.emplace_back(a, b, area[t] * (g[t][j][0] * g[t][k][0] + g[t][j][1] * g[t][k][1]));
        }
      }
    if (!solver[d].compute(n[d], trips)) return;
  }
  for (int t = 0; t < nt; ++t) {
    const auto& f = c.tris[t];
    floor_area[t] = 0.5 * std::min(0.05 * area[t] * 2, 0.5 * signed_area2(uv[f[0]], uv[f[1]], uv[f[2]]));
  }
  Eigen::MatrixXd rhs(std::max(n[0], n[1]), 2);
  std::array<Eigen::VectorXd, 2> x;
  Eigen::MatrixXd xx;
  std::vector<std::array<double, 4>> R(nt);
  for (int it = 0; it < iterations; ++it) {
    // Local step: the rotation closest to each triangle's Jacobian.
    for (int t = 0; t < nt; ++t) {
      const auto& f = c.tris[t];
      double J[4] = {0, 0, 0, 0};  // [Ju; Jv]
      for (int j = 0; j < 3; ++j) {
        J[0] += uv[f[j]][0] * g[t][j][0], J[1] += uv[f[j]][0] * g[t][j][1];
        J[2] += uv[f[j]][1] * g[t][j][0], J[3] += uv[f[j]][1] * g[t][j][1];
      }
      // Closest rotation of a 2×2 matrix: normalise its conformal part.
      const double a = J[0] + J[3], b = J[2] - J[1];
      const double l = std::hypot(a, b);
      const double cs = l > 0 ? a / l : 1, sn = l > 0 ? b / l : 0;
      R[t] = {cs, -sn, sn, cs};
    }
    // Global step.
    rhs.setZero();
    for (int t = 0; t < nt; ++t)
      for (int j = 0; j < 3; ++j)
        for (int d = 0; d < 2; ++d) {
          const int a = id[d][c.tris[t][j]];
          if (a < 0) continue;
          rhs(a, d) += area[t] * (g[t][j][0] * R[t][2 * d] + g[t][j][1] * R[t][2 * d + 1]);
        }
    // Fixed coordinates: move their known values to the right-hand side.
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        const int vk = c.tris[t][k];
        if (id[0][vk] >= 0 && id[1][vk] >= 0) continue;
        for (int j = 0; j < 3; ++j) {
          const double w = area[t] * (g[t][j][0] * g[t][k][0] + g[t][j][1] * g[t][k][1]);
          for (int d = 0; d < 2; ++d) {
            const int a = id[d][c.tris[t][j]];
            if (a < 0 || id[d][vk] >= 0) continue;
            rhs(a, d) -= w * uv[vk][d];
          }
        }
      }
    if (same) {
      if (!solver[0].solve(rhs, xx)) return;
      x[0] = xx.col(0), x[1] = xx.col(1);
    } else {
      for (int d = 0; d < 2; ++d)
        if (n[d] > 0) {
          if (!solver[d].solve(rhs.col(d).head(n[d]), xx)) return;
          x[d] = xx.col(0);
        }
    }
    if (!x[0].allFinite() || !x[1].allFinite()) return;
    auto target = [&](int v, int d) { return id[d][v] < 0 ? uv[v][d] : x[d][id[d][v]]; };
    // Line search along uv → target: the largest step ≤ 1 that keeps each
    // signed area above its floor (so none reaches 0).
    double alpha = 1;
    double moved = 0;
    for (int t = 0; t < nt; ++t) {
      const auto& f = c.tris[t];
      Vec2 p[3], d[3];
      for (int j = 0; j < 3; ++j) {
        p[j] = uv[f[j]];
        d[j] = {target(f[j], 0) - p[j][0], target(f[j], 1) - p[j][1]};
      }
      const Vec2 e1{p[1][0] - p[0][0], p[1][1] - p[0][1]}, e2{p[2][0] - p[0][0], p[2][1] - p[0][1]};
      const Vec2 d1{d[1][0] - d[0][0], d[1][1] - d[0][1]}, d2{d[2][0] - d[0][0], d[2][1] - d[0][1]};
      const double qa = 0.5 * cross2(d1, d2);
      const double qb = 0.5 * (cross2(e1, d2) + cross2(d1, e2));
      const double qc = 0.5 * cross2(e1, e2) - floor_area[t];
      if (qc <= 0) {  // already at its floor: it may not shrink
        if (qb < 0 || (qb == 0 && qa < 0)) alpha = 0;
        continue;
      }
      alpha = std::min(alpha, first_root(qa, qb, qc));
    }
    if (!(alpha > 1e-6)) break;
    if (alpha < 1) alpha *= 0.95;
    for (int v = 0; v < nv; ++v) {
      if (id[0][v] < 0 && id[1][v] < 0) continue;
      const double du = alpha * (target(v, 0) - uv[v][0]), dv = alpha * (target(v, 1) - uv[v][1]);
      uv[v][0] += du, uv[v][1] += dv;
      moved = std::max(moved, std::abs(du) + std::abs(dv));
    }
    if (moved < 1e-9 * std::sqrt(std::max(1e-300, [&] {
          double s = 0;
          for (double a : area) s += a;
          return s;
        }())))
      break;
  }
}

double hull_fill(const ChartMesh& c, const std::vector<Vec2>& uv) {
  double a2 = 0;
  for (const auto& t : c.tris) a2 += 0.5 * signed_area2(uv[t[0]], uv[t[1]], uv[t[2]]);
  std::vector<Vec2> outline;
  for (const auto& loop : c.boundary_loops)
    for (int v : loop) outline.push_back(uv[v]);
  const auto hull = convex_hull(outline.empty() ? uv : std::move(outline));
  double ah = 0;
  if (hull.size() >= 3)
    for (size_t i = 0; i < hull.size(); ++i) ah += 0.5 * cross2(hull[i], hull[(i + 1) % hull.size()]);
  return ah > 0 && a2 > 0 ? a2 / ah : 0;
}

double mean_conformal(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames,
                      const std::vector<Vec2>& uv) {
  double sum = 0, wsum = 0;
  for (size_t t = 0; t < c.nt(); ++t) {
    const auto& q = frames[t];
    const auto& f = c.tris[t];
    const double det = q[1][0] * q[2][1] - q[2][0] * q[1][1];
    if (!(std::abs(det) > 0)) continue;
    // J = [x1 - x0, x2 - x0] · inv([q1, q2]).
    const double a0 = uv[f[1]][0] - uv[f[0]][0], a1 = uv[f[2]][0] - uv[f[0]][0];
    const double b0 = uv[f[1]][1] - uv[f[0]][1], b1 = uv[f[2]][1] - uv[f[0]][1];
    const double i00 = q[2][1] / det, i01 = -q[2][0] / det, i10 = -q[1][1] / det, i11 = q[1][0] / det;
    const double j00 = a0 * i00 + a1 * i10, j01 = a0 * i01 + a1 * i11;
    const double j10 = b0 * i00 + b1 * i10, j11 = b0 * i01 + b1 * i11;
    // Singular values: |conformal part| ± |anti-conformal part|.
    const double cp = 0.5 * std::hypot(j00 + j11, j10 - j01), ap = 0.5 * std::hypot(j00 - j11, j10 + j01);
    const double w = 0.5 * std::abs(det);
    sum += w * (cp > ap ? std::min((cp + ap) / (cp - ap), 1e6) : 1e6);
    wsum += w;
  }
  return wsum > 0 ? sum / wsum : 1;
}

bool straighten_strip(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames, int iterations,
                      double max_stretch, std::vector<Vec2>& uv) {
  if (!c.is_disk() || c.nt() < 2) return false;
  const auto& loop = c.boundary_loops[0];
  const int n = static_cast<int>(loop.size());
  if (n < 4) return false;
  // Turning at each boundary vertex, positive where the outline is convex.
  std::vector<double> turn(n);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 &p = uv[loop[(i + n - 1) % n]], &q = uv[loop[i]], &r = uv[loop[(i + 1) % n]];
    const Vec2 d1{q[0] - p[0], q[1] - p[1]}, d2{r[0] - q[0], r[1] - q[1]};
    turn[i] = std::atan2(cross2(d1, d2), d1[0] * d2[0] + d1[1] * d2[1]);
    total += turn[i];
  }
  const double sign = total >= 0 ? 1 : -1;
  for (double& t : turn) t *= sign;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::partial_sort(order.begin(), order.begin() + std::min(n, 5), order.end(),
                    [&](int x, int y) { return turn[x] > turn[y]; });
  if (turn[order[3]] < kStripCorner || (n > 4 && turn[order[4]] >= kStripCorner)) return false;
  std::array<int, 4> corner{order[0], order[1], order[2], order[3]};
  std::sort(corner.begin(), corner.end());
  // 3D length of each side (corner k to corner k + 1 along the loop).
  auto edge3 = [&](int i) { return norm3(sub3(c.pos[loop[(i + 1) % n]], c.pos[loop[i]])); };
  std::array<double, 4> len{0, 0, 0, 0};
  for (int k = 0; k < 4; ++k)
    for (int i = corner[k]; i != corner[(k + 1) % 4]; i = (i + 1) % n) len[k] += edge3(i);
  // The ends: the pair of opposite sides shorter together.
  const int e0 = len[0] + len[2] <= len[1] + len[3] ? 0 : 1;
  const double ends = len[e0] + len[e0 + 2], sides = len[e0 + 1] + len[(e0 + 3) % 4];
  if (!(ends > 0) || sides < kStripAspect * ends) return false;
  // Already about as straight as its hull: nothing to gain.
  const double fill = hull_fill(c, uv);
  if (!(fill > 0 && fill < kStripConvexity)) return false;
  // Laid out on the quadrilateral rc (corners in the loop's order from the
  // start of the first long side): sides by 3D arc length, interior by
  // Tutte, then ARAP with the corners held, the long sides (horizontal)
  // sliding along themselves and the ends sliding (ends_slide: vertical
  // ends) or held.
  const auto lay_out = [&](const std::array<Vec2, 4>& rc, bool ends_slide, std::vector<Vec2>& out) {
    out.assign(uv.size(), {0, 0});
    std::vector<std::array<uint8_t, 2>> fixed(uv.size(), {0, 0});
    for (int s = 0; s < 4; ++s) {
      const int k = (e0 + 1 + s) % 4;  // side k runs from rc[s] to rc[s + 1]
      const Vec2 &from = rc[s], &to = rc[(s + 1) % 4];
      double at = 0;
      for (int i = corner[k]; i != corner[(k + 1) % 4]; i = (i + 1) % n) {
        const double f = len[k] > 0 ? at / len[k] : 0;
        const int v = loop[i];
        out[v] = {from[0] + f * (to[0] - from[0]), from[1] + f * (to[1] - from[1])};
        // Long sides (s = 0, 2) slide in u, ends in v (or not at all); corners stay.
        fixed[v] = i == corner[k] ? std::array<uint8_t, 2>{1, 1}
                   : s % 2 == 0   ? std::array<uint8_t, 2>{0, 1}
                                  : std::array<uint8_t, 2>{1, static_cast<uint8_t>(ends_slide ? 0 : 1)};
        at += edge3(i);
      }
    }
    if (!tutte_interior(c, out) || count_non_positive(c, out, 1e-10) > 0) return false;
    arap(c, frames, iterations, out, &fixed);
    normalise_scale(c, out);
    return count_non_positive(c, out, 1e-10) == 0 && area_stretch(c, out).max <= max_stretch &&
           mean_conformal(c, frames, out) <= kStripConformal;
  };
  // A rectangle: the mean side length by the mean end length, in the loop's
  // own orientation, mirrored when the loop runs clockwise (so every
  // triangle keeps its orientation).
  const double vs = sign;
  std::vector<Vec2> out;
  {
    const double L = 0.5 * sides, W = 0.5 * ends;
    if (lay_out({Vec2{0, 0}, Vec2{L, 0}, Vec2{L, vs * W}, Vec2{0, vs * W}}, true, out)) {
      uv = std::move(out);
      return true;
    }
  }
  // Else the ends at the slant they have: a strip cut across at an angle
  // (along a quad's diagonal, say) is a parallelogram when laid straight,
  // and forcing right angles at its ends shears it. Each end as it leaves
  // the long side before it in the flattening: its run along that side and
  // across it (towards the inside); the width is their mean across, and
  // the length evens out the two sides' errors.
  const auto at_corner = [&](int s) { return loop[corner[(e0 + 1 + s) % 4]]; };
  const auto direction = [&](int from, int to) {  // unit vector between two loop positions
    const Vec2 d{uv[loop[to]][0] - uv[loop[from]][0], uv[loop[to]][1] - uv[loop[from]][1]};
    const double l = std::hypot(d[0], d[1]);
    return l > 0 ? Vec2{d[0] / l, d[1] / l} : Vec2{1, 0};
  };
  // End 1 runs from corner 1 to corner 2, after side 1's last edge.
  const int c1 = corner[(e0 + 2) % 4];
  const Vec2 t1 = direction((c1 + n - 1) % n, c1);
  // End 2 runs from corner 3 to corner 0, before side 1's first edge.
  const int c0 = corner[(e0 + 1) % 4];
  const Vec2 t0 = direction(c0, (c0 + 1) % n);
  const auto frame = [&](Vec2 t, Vec2 d) {  // (along t, across towards the inside)
    const Vec2 in{-vs * t[1], vs * t[0]};
    return Vec2{d[0] * t[0] + d[1] * t[1], d[0] * in[0] + d[1] * in[1]};
  };
  const Vec2 &p0 = uv[at_corner(0)], &p1 = uv[at_corner(1)], &p2 = uv[at_corner(2)], &p3 = uv[at_corner(3)];
  const Vec2 e1 = frame(t1, {p2[0] - p1[0], p2[1] - p1[1]});
  const Vec2 e2 = frame(t0, {p0[0] - p3[0], p0[1] - p3[1]});  // across < 0: towards side 1
  const double W = 0.5 * (e1[1] - e2[1]);
  const double a = e1[0] + e2[0];  // side 2 is this much longer than side 1
  const double L = 0.5 * (len[(e0 + 1) % 4] + len[(e0 + 3) % 4] - a);
  if (!(W > 0) || !(L > 0) || !(L + a > 0)) return false;
  if (lay_out({Vec2{0, 0}, Vec2{L, 0}, Vec2{L + e1[0], vs * W}, Vec2{-e2[0], vs * W}}, false, out)) {
    uv = std::move(out);
    return true;
  }
  return false;
}

}  // namespace seamgen::atlas_detail
