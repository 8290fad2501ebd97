// Flattening a disk chart: LSCM, Tutte, ARAP with a flip-free line search,
// and the distortion measures.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <limits>

#include "atlas/atlas_internal.h"

namespace seamgen::atlas_detail {

double tri_area3(const ChartMesh& c, int t) {
  const auto& f = c.tris[t];
  return 0.5 * norm3(cross3(sub3(c.pos[f[1]], c.pos[f[0]]), sub3(c.pos[f[2]], c.pos[f[0]])));
}

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Trip = Eigen::Triplet<double>;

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
  SpMat K(nf, nf);
  K.setFromTriplets(trips.begin(), trips.end());
  Eigen::SimplicialLDLT<SpMat> solver(K);
  if (solver.info() != Eigen::Success) return false;
  Eigen::VectorXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
  uv.assign(nv, {0, 0});
  for (int j = 0; j < 2 * nv; ++j) {
    const double val = free_id[j] >= 0 ? x[free_id[j]] : fixed[j];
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
  SpMat L(n, n);
  L.setFromTriplets(trips.begin(), trips.end());
  Eigen::SimplicialLDLT<SpMat> solver(L);
  if (solver.info() != Eigen::Success) return false;
  Eigen::MatrixXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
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
          std::vector<Vec2>& uv) {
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
  // Cotangent Laplacian Σ A g_j·g_k, vertex 0 pinned (translation).
  const int pin = 0;
  auto fid = [&](int v) { return v < pin ? v : (v == pin ? -1 : v - 1); };
  std::vector<Trip> trips;
  trips.reserve(nt * 9);
  for (int t = 0; t < nt; ++t)
    for (int j = 0; j < 3; ++j) {
      const int a = fid(c.tris[t][j]);
      if (a < 0) continue;
      for (int k = 0; k < 3; ++k) {
        const int b = fid(c.tris[t][k]);
        if (b < 0) continue;
        trips.emplace_back(a, b, area[t] * (g[t][j][0] * g[t][k][0] + g[t][j][1] * g[t][k][1]));
      }
    }
  const int n = nv - 1;
  if (n <= 0) return;
  SpMat L(n, n);
  L.setFromTriplets(trips.begin(), trips.end());
  Eigen::SimplicialLDLT<SpMat> solver(L);
  if (solver.info() != Eigen::Success) return;
  for (int t = 0; t < nt; ++t) {
    const auto& f = c.tris[t];
    floor_area[t] = 0.5 * std::min(0.05 * area[t] * 2, 0.5 * signed_area2(uv[f[0]], uv[f[1]], uv[f[2]]));
  }
  Eigen::MatrixXd rhs(n, 2);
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
      for (int j = 0; j < 3; ++j) {
        const int a = fid(c.tris[t][j]);
        if (a < 0) continue;
        rhs(a, 0) += area[t] * (g[t][j][0] * R[t][0] + g[t][j][1] * R[t][1]);
        rhs(a, 1) += area[t] * (g[t][j][0] * R[t][2] + g[t][j][1] * R[t][3]);
      }
    // Pinned vertex: move its known value to the right-hand side.
    for (int t = 0; t < nt; ++t) {
      int jp = -1;
      for (int j = 0; j < 3; ++j)
        if (c.tris[t][j] == pin) jp = j;
      if (jp < 0) continue;
      for (int j = 0; j < 3; ++j) {
        const int a = fid(c.tris[t][j]);
        if (a < 0) continue;
        const double w = area[t] * (g[t][j][0] * g[t][jp][0] + g[t][j][1] * g[t][jp][1]);
        rhs(a, 0) -= w * uv[pin][0];
        rhs(a, 1) -= w * uv[pin][1];
      }
    }
    Eigen::MatrixXd x = solver.solve(rhs);
    if (!x.allFinite()) return;
    // Line search along uv → target: the largest step ≤ 1 that keeps each
    // signed area above its floor (so none reaches 0).
    double alpha = 1;
    double moved = 0;
    for (int t = 0; t < nt; ++t) {
      const auto& f = c.tris[t];
      Vec2 p[3], d[3];
      for (int j = 0; j < 3; ++j) {
        p[j] = uv[f[j]];
        const int a = fid(f[j]);
        d[j] = a < 0 ? Vec2{0, 0} : Vec2{x(a, 0) - p[j][0], x(a, 1) - p[j][1]};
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
      const int a = fid(v);
      if (a < 0) continue;
      const double du = alpha * (x(a, 0) - uv[v][0]), dv = alpha * (x(a, 1) - uv[v][1]);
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

}  // namespace seamgen::atlas_detail
