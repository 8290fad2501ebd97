// build_atlas: known answers on small shapes, always-valid atlases on the
// fixture meshes, and the validity checker itself.
#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "atlas/atlas.h"
#include "atlas/spd_solver.h"
#include "atlas/atlas_internal.h"
#include "seams/dataset.h"
#include "base/error.h"
#include "mesh/mesh.h"
#include "eval/metrics.h"
#include "io/obj_writer.h"
#include "seams/seams.h"
#include "seamgen/seamgen.h"
#include "test_meshes.h"

using namespace seamgen;
using namespace seamgen::testing;

namespace {

Mesh mesh_of(const Shape& s) { return build_mesh(without_uvs(s), BuildOptions{}, nullptr); }

std::vector<int> seams_of(const Mesh& m, const Shape& s) {
  std::vector<int> out;
  for (const auto& [a, b] : s.seams) {
    const int e = m.find_edge(m.input_to_vertex[a], m.input_to_vertex[b]);
    REQUIRE(e >= 0);
    out.push_back(e);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A flat W x H grid of unit quads in z = 0, two triangles each; vertex
// (i, j) is j * (W + 1) + i.
Shape flat_quads(int W, int H) {
  Shape s;
  for (int j = 0; j <= H; ++j)
    for (int i = 0; i <= W; ++i) s.positions.push_back({double(i), double(j), 0.0});
  auto id = [&](int i, int j) { return j * (W + 1) + i; };
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      s.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

// The unit square in n x n quads, tilted about the x axis.
Shape grid(int n, double tilt = 0.3) {
  Shape s = flat_quads(n, n);
  for (Vec3& p : s.positions) {
    const double x = p[0] / n, y = p[1] / n;
    p = {x, y * std::cos(tilt), y * std::sin(tilt)};
  }
  return s;
}

Shape uv_sphere(int rings, int segments) {
  Shape s;
  s.positions.push_back({0, -1, 0});
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * k / segments;
      s.positions.push_back({std::sin(th) * std::cos(ph), -std::cos(th), std::sin(th) * std::sin(ph)});
    }
  s.positions.push_back({0, 1, 0});
  const int top = static_cast<int>(s.positions.size()) - 1;
  auto id = [&](int r, int k) { return 1 + (r - 1) * segments + (k % segments); };
  for (int k = 0; k < segments; ++k) s.tris.push_back({0, id(1, k + 1), id(1, k)});
  for (int r = 1; r + 1 < rings; ++r)
    for (int k = 0; k < segments; ++k) {
      s.tris.push_back({id(r, k), id(r, k + 1), id(r + 1, k + 1)});
      s.tris.push_back({id(r, k), id(r + 1, k + 1), id(r + 1, k)});
    }
  for (int k = 0; k < segments; ++k) s.tris.push_back({top, id(rings - 1, k), id(rings - 1, k + 1)});
  return s;
}

// A ramp band around the y axis turning `turns` times (r in [1, 2]): its
// flattening is a ring sector of more than 360°, so it overlaps itself
// unless split.
Shape spiral_band(double turns, int steps_per_turn = 24, double pitch = 0.15) {
  Shape s;
  const int n = static_cast<int>(turns * steps_per_turn);
  for (int i = 0; i <= n; ++i) {
    const double a = 2 * M_PI * i / steps_per_turn;
    for (double r : {1.0, 2.0}) s.positions.push_back({r * std::cos(a), pitch * a, r * std::sin(a)});
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1, c = 2 * i + 3, d = 2 * i + 2;
    s.tris.push_back({a, c, b});
    s.tris.push_back({a, d, c});
  }
  return s;
}

double tri_area3(const Mesh& m, int t) { return triangle_area(m, t); }

void require_valid(const Mesh& m, const Atlas& a) {
  REQUIRE(a.tri_uv.size() == m.num_tris());
  const AtlasCheck c = check_atlas(m, a);
  INFO(c.first_problem);
  REQUIRE(c.valid());
  for (int ch : a.tri_chart) REQUIRE((ch >= 0 && ch < a.num_charts));
}

// Per-chart UV/3D area ratios all equal (one texel density).
void require_one_density(const Mesh& m, const Atlas& a, double tol) {
  std::vector<double> a2(a.num_charts, 0), a3(a.num_charts, 0);
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const auto& u = a.tri_uv[t];
    a2[a.tri_chart[t]] += 0.5 * ((u[1][0] - u[0][0]) * (u[2][1] - u[0][1]) - (u[1][1] - u[0][1]) * (u[2][0] - u[0][0]));
    a3[a.tri_chart[t]] += tri_area3(m, static_cast<int>(t));
  }
  const double r0 = a2[0] / a3[0];
  for (int c = 1; c < a.num_charts; ++c) REQUIRE(a2[c] / a3[c] == Approx(r0).epsilon(tol));
}

int count_charts(const Atlas& a) {
  return static_cast<int>(std::set<int>(a.tri_chart.begin(), a.tri_chart.end()).size());
}

}  // namespace

TEST_CASE("small systems are solved dense, larger ones sparse, to the same solution", "[atlas][solve]") {
  // The path Laplacian plus a diagonal shift (positive definite), its
  // entries as duplicate triplets the way the flattening adds them.
  for (const int n : {1, 5, 40, 64, 65, 200}) {
    INFO("n = " << n);
    std::vector<Eigen::Triplet<double>> trips;
    for (int i = 0; i < n; ++i) trips.emplace_back(i, i, 0.25), trips.emplace_back(i, i, 0.25);
    for (int i = 0; i + 1 < n; ++i) {
      trips.emplace_back(i, i, 1.0), trips.emplace_back(i + 1, i + 1, 1.0);
      trips.emplace_back(i, i + 1, -1.0), trips.emplace_back(i + 1, i, -1.0);
    }
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (const auto& t : trips) a(t.row(), t.col()) += t.value();
    Eigen::MatrixXd b(n, 2);
    for (int i = 0; i < n; ++i) b(i, 0) = std::sin(i + 1.0), b(i, 1) = i % 3 - 1.0;
    atlas_detail::SpdSolver s;
    REQUIRE(s.compute(n, trips));
    CHECK(s.dense() == (n <= atlas_detail::SpdSolver::kDenseMax));
    Eigen::MatrixXd x;
    REQUIRE(s.solve(b, x));
    CHECK((a * x - b).norm() <= 1e-10 * b.norm());
    REQUIRE(s.solve(b.col(1), x));  // a single column too
    CHECK((a * x - b.col(1)).norm() <= 1e-10 * b.col(1).norm());
  }
  // Not positive definite (a zero row): refused, whichever the size.
  for (const int n : {4, 100}) {
    std::vector<Eigen::Triplet<double>> trips;
    for (int i = 1; i < n; ++i) trips.emplace_back(i, i, 1.0);
    atlas_detail::SpdSolver s;
    CHECK_FALSE(s.compute(n, trips));
  }
}

TEST_CASE("a plane grid is one chart, without distortion", "[atlas]") {
  // 16, 36 and 81 vertices: the flattening's systems solved dense (up to 64
  // unknowns), one of each kind, and sparse.
  const int n = GENERATE(3, 5, 8);
  INFO("grid " << n);
  const Shape s = grid(n);
  const Mesh m = mesh_of(s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, {}, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(a.num_charts == 1);
  CHECK(rep.charts == 1);
  CHECK(rep.max_area_stretch == Approx(1).epsilon(1e-6));
  CHECK(rep.added_disk_edges + rep.added_boundary_edges + rep.added_stretch_edges == 0);
  CHECK(a.seam_edges.empty());
  // Conformal: every UV angle equals its 3D angle.
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto& p = m.positions;
      const auto& f = m.tris[t];
      const Vec3 a3 = p[f[k]], b3 = p[f[(k + 1) % 3]], c3 = p[f[(k + 2) % 3]];
      auto ang3 = [](Vec3 o, Vec3 x, Vec3 y) {
        double d = 0, nx = 0, ny = 0;
        for (int i = 0; i < 3; ++i) d += (x[i] - o[i]) * (y[i] - o[i]), nx += (x[i] - o[i]) * (x[i] - o[i]), ny += (y[i] - o[i]) * (y[i] - o[i]);
        return std::acos(d / std::sqrt(nx * ny));
      };
      const auto& u = a.tri_uv[t];
      const Vec2 a2 = u[k], b2 = u[(k + 1) % 3], c2 = u[(k + 2) % 3];
      const double d = (b2[0] - a2[0]) * (c2[0] - a2[0]) + (b2[1] - a2[1]) * (c2[1] - a2[1]);
      const double n = std::hypot(b2[0] - a2[0], b2[1] - a2[1]) * std::hypot(c2[0] - a2[0], c2[1] - a2[1]);
      CHECK(std::acos(d / n) == Approx(ang3(a3, b3, c3)).margin(1e-6));
    }
  // A single square chart fills most of the square.
  CHECK(rep.utilisation > 0.9);
}

namespace {

// Seams up column n/2 of grid(n), from its border `len` edges into it.
void add_slit(Shape& s, int n, int len) {
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  s.seams.clear();
  for (int j = 0; j < len; ++j) s.seams.insert({id(n / 2, j), id(n / 2, j + 1)});
}

}  // namespace

TEST_CASE("a seam slit that flattens closed is no seam in the atlas", "[atlas]") {
  // A seam from the border of a plane grid three edges into it: the plane
  // flattens as it is, so both sides of the slit land on the same UVs. The
  // atlas makes each end vertex one UV point and does not list the slit as a
  // seam, so a file written from it shows no seam there either.
  const int n = 8;
  Shape s = grid(n);
  add_slit(s, n, 3);
  const Mesh m = mesh_of(s);
  const std::vector<int> seams = seams_of(m, s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, seams, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(a.num_charts == 1);
  CHECK(rep.input_seam_edges == 3);
  CHECK(rep.closed_slit_edges == 3);
  for (int e : seams) CHECK_FALSE(std::binary_search(a.seam_edges.begin(), a.seam_edges.end(), e));
  CHECK(a.seam_edges.empty());
  // Every triangle corner at a mesh vertex has the very same UV.
  std::vector<std::vector<Vec2>> at(m.num_vertices());
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (int k = 0; k < 3; ++k) at[m.tris[t][k]].push_back(a.tri_uv[t][k]);
  for (const auto& list : at)
    for (const Vec2& u : list) CHECK((u[0] == list[0][0] && u[1] == list[0][1]));
  // The seam reader agrees: no seam in the UVs.
  Mesh uvd = m;
  uvd.tri_uv = a.tri_uv;
  uvd.tri_has_uv.assign(m.num_tris(), 1);
  uvd.has_uv = true;
  CHECK(seam_edges_from_uv(uvd).empty());
}

TEST_CASE("a seam slit that opens stays a seam", "[atlas]") {
  // The same slit on a saddle-shaped bump opens as it flattens: it stays a seam.
  const int n = 8;
  Shape s = grid(n, 0);
  for (auto& p : s.positions) {
    const double x = p[0] - 0.5, y = p[1] - 0.5;
    p[2] = 0.6 * std::exp(-12 * (x * x + y * y));
  }
  add_slit(s, n, 4);
  const Mesh m = mesh_of(s);
  const std::vector<int> seams = seams_of(m, s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, seams, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(rep.closed_slit_edges == 0);
  for (int e : seams) CHECK(std::binary_search(a.seam_edges.begin(), a.seam_edges.end(), e));
}

TEST_CASE("a cube cut along all 12 edges gives 6 square charts", "[atlas]") {
  Shape s = cube_cross();
  s.seams.clear();
  // The 12 cube edges are the mesh edges between triangles of different faces.
  const Mesh m0 = mesh_of(s);
  std::vector<int> seams;
  for (size_t e = 0; e < m0.edges.size(); ++e) {
    const Vec3 n0 = triangle_normal(m0, m0.edge_tris[e][0]), n1 = triangle_normal(m0, m0.edge_tris[e][1]);
    if (n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2] < 0.5) seams.push_back(static_cast<int>(e));
  }
  REQUIRE(seams.size() == 12);
  AtlasReport rep;
  const Atlas a = build_atlas(m0, seams, AtlasOptions{}, &rep);
  require_valid(m0, a);
  CHECK(a.num_charts == 6);
  CHECK(rep.max_area_stretch == Approx(1).epsilon(1e-6));
  CHECK(rep.added_disk_edges + rep.added_boundary_edges + rep.added_stretch_edges == 0);
  CHECK(a.seam_edges == seams);
  require_one_density(m0, a, 1e-6);  // UVs are float32 values
  CHECK(rep.utilisation > 0.5);
}

TEST_CASE("the cube cross is one chart that unfolds flat", "[atlas]") {
  const Shape s = cube_cross();
  const Mesh m = mesh_of(s);
  const std::vector<int> seams = seams_of(m, s);
  REQUIRE(seams.size() == 7);
  AtlasReport rep;
  const Atlas a = build_atlas(m, seams, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(a.num_charts == 1);
  CHECK(rep.max_area_stretch < 1.01);  // the cross net is developable
  CHECK(a.seam_edges == seams);
  // The same from UVs written by an exporter.
  const Mesh m2 = build_mesh(with_uvs(s, true), BuildOptions{}, nullptr);
  const Atlas a2 = build_atlas(m2, seam_edges_from_uv(m2), AtlasOptions{}, nullptr);
  require_valid(m2, a2);
  CHECK(a2.num_charts == 1);
}

TEST_CASE("a closed sphere without seams is cut open into disks", "[atlas]") {
  const Shape s = uv_sphere(10, 16);
  const Mesh m = mesh_of(s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, {}, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(rep.added_disk_edges > 0);
  CHECK(a.num_charts >= 1);
  CHECK(a.num_charts <= 4);
  CHECK(rep.max_area_stretch <= 4.0);
  CHECK(!rep.notes.empty());
  CHECK(!a.seam_edges.empty());
}

TEST_CASE("a closed cube without seams is opened", "[atlas]") {
  Shape s = cube_cross();
  s.seams.clear();
  const Mesh m = mesh_of(s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, {}, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(rep.added_disk_edges > 0);
}

TEST_CASE("a torus with one loop needs one more cut", "[atlas]") {
  Shape s = torus_two_loops(16, 8);
  // Keep only the meridian (the ring around the tube at u = 0).
  std::set<std::pair<int, int>> meridian;
  for (int j = 0; j < 8; ++j) {
    const int a = j, b = (j + 1) % 8;
    meridian.insert({std::min(a, b), std::max(a, b)});
  }
  s.seams = meridian;
  const Mesh m = mesh_of(s);
  const auto seams = seams_of(m, s);
  REQUIRE(seams.size() == 8);
  AtlasReport rep;
  const Atlas a = build_atlas(m, seams, AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(rep.added_boundary_edges + rep.added_disk_edges > 0);
  CHECK(rep.added_boundary_edges > 0);  // the tube's two rims joined
  // The torus without any seam: handles cut (2 loops).
  AtlasReport rep2;
  const Atlas a2 = build_atlas(m, {}, AtlasOptions{}, &rep2);
  require_valid(m, a2);
  CHECK(rep2.added_disk_edges > 0);
  // Both artist loops: one chart, already a disk.
  const Shape s3 = torus_two_loops(16, 8);
  const Mesh m3 = mesh_of(s3);
  AtlasReport rep3;
  const Atlas a3 = build_atlas(m3, seams_of(m3, s3), AtlasOptions{}, &rep3);
  require_valid(m3, a3);
  CHECK(rep3.added_disk_edges + rep3.added_boundary_edges == 0);
}

TEST_CASE("a band turning 1.5 times flattens only after splitting", "[atlas]") {
  const Shape s = spiral_band(1.5, 24, 0.05);
  const Mesh m = mesh_of(s);
  AtlasReport rep;
  AtlasOptions opt;
  opt.max_stretch = 1e9;  // only the overlap forces the split
  const Atlas a = build_atlas(m, {}, opt, &rep);
  require_valid(m, a);
  CHECK(rep.split_charts >= 1);
  CHECK(a.num_charts >= 2);
  CHECK(rep.added_stretch_edges > 0);
  bool noted = false;
  for (const auto& n : rep.notes) noted = noted || n.find("split") != std::string::npos;
  CHECK(noted);
}

TEST_CASE("cylinder, capsule and torus artist seams give valid atlases", "[atlas]") {
  for (const Shape& s : {cylinder_loop_cut(12), capsule_character(12), torus_two_loops(16, 8)}) {
    const Mesh m = mesh_of(s);
    const auto seams = seams_of(m, s);
    AtlasReport rep;
    const Atlas a = build_atlas(m, seams, AtlasOptions{}, &rep);
    require_valid(m, a);
    CHECK(a.num_charts == count_charts(a));
    CHECK(rep.max_area_stretch <= 4.0);
    require_one_density(m, a, 1e-6);
    // Every input seam that opens stays a seam.
    for (int e : a.seam_edges) REQUIRE(!m.is_boundary_edge(e));
  }
}

TEST_CASE("the margin keeps charts apart and off the border", "[atlas]") {
  Shape s = cube_cross();
  const Mesh m = mesh_of(s);
  std::vector<int> seams;
  for (size_t e = 0; e < m.edges.size(); ++e) {
    const Vec3 n0 = triangle_normal(m, m.edge_tris[e][0]), n1 = triangle_normal(m, m.edge_tris[e][1]);
    if (n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2] < 0.5) seams.push_back(static_cast<int>(e));
  }
  AtlasOptions opt;
  opt.margin = 0.05;
  const Atlas a = build_atlas(m, seams, opt, nullptr);
  require_valid(m, a);
  std::vector<std::array<double, 4>> box(a.num_charts, {1e9, 1e9, -1e9, -1e9});
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (const Vec2& p : a.tri_uv[t]) {
      auto& b = box[a.tri_chart[t]];
      b = {std::min(b[0], p[0]), std::min(b[1], p[1]), std::max(b[2], p[0]), std::max(b[3], p[1])};
    }
  for (int i = 0; i < a.num_charts; ++i) {
    CHECK(box[i][0] >= 0.05 - 1e-9);
    CHECK(box[i][1] >= 0.05 - 1e-9);
    CHECK(box[i][2] <= 0.95 + 1e-9);
    CHECK(box[i][3] <= 0.95 + 1e-9);
    for (int j = i + 1; j < a.num_charts; ++j) {
      const double gx = std::max(box[j][0] - box[i][2], box[i][0] - box[j][2]);
      const double gy = std::max(box[j][1] - box[i][3], box[i][1] - box[j][3]);
      CHECK(std::max(gx, gy) >= 0.05 - 1e-9);
    }
  }
}

TEST_CASE("check_atlas finds flips, zero areas, overlaps and range errors", "[atlas][check]") {
  const Shape s = grid(2, 0);
  const Mesh m = mesh_of(s);
  Atlas a = build_atlas(m, {}, AtlasOptions{}, nullptr);
  REQUIRE(check_atlas(m, a).valid());
  auto uv = a.tri_uv;
  {  // mirror corner 0 across the opposite edge: flipped, over a neighbour
    const Vec2 p = uv[0][0], a0 = uv[0][1], b0 = uv[0][2];
    const double dx = b0[0] - a0[0], dy = b0[1] - a0[1];
    const double t = ((p[0] - a0[0]) * dx + (p[1] - a0[1]) * dy) / (dx * dx + dy * dy);
    const Vec2 f{a0[0] + t * dx, a0[1] + t * dy};
    uv[0][0] = {2 * f[0] - p[0], 2 * f[1] - p[1]};
  }
  AtlasCheck c = check_atlas(m, uv);
  CHECK(c.flipped == 1);
  CHECK(c.overlaps >= 1);
  uv = a.tri_uv;
  std::swap(uv[0][1], uv[0][2]);
  CHECK(check_atlas(m, uv).flipped == 1);
  uv = a.tri_uv;
  uv[1][2] = uv[1][1];
  CHECK(check_atlas(m, uv).degenerate == 1);
  uv = a.tri_uv;
  for (auto& p : uv[3]) p[0] += 2;
  CHECK(check_atlas(m, uv).outside == 1);
  uv = a.tri_uv;
  for (size_t t = 0; t < uv.size(); ++t)
    if (t != 0) uv[t] = uv[0];  // all stacked
  CHECK(check_atlas(m, uv).overlaps >= 1);
  uv = a.tri_uv;
  uv.pop_back();
  CHECK(check_atlas(m, uv).wrong_size == 1);
  CHECK(!check_atlas(m, uv).first_problem.empty());
}

TEST_CASE("bad arguments are reported", "[atlas]") {
  const Mesh m = mesh_of(grid(2));
  CHECK_THROWS_AS(build_atlas(m, {999}, AtlasOptions{}, nullptr), Error);
  AtlasOptions opt;
  opt.margin = 0.5;
  CHECK_THROWS_AS(build_atlas(m, {}, opt, nullptr), Error);
}

TEST_CASE("the artist seams of every fixture part give valid atlases", "[atlas][fixture]") {
  const std::string dir = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/fixture";
  int parts = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    if (f.path().extension() != ".obj") continue;
    const InputMesh in = load_mesh(f.path().string());
    const Mesh mesh = build_mesh(in, BuildOptions{}, nullptr);
    std::vector<int> comp;
    const int nc = connected_components(mesh, comp);
    for (int c = 0; c < nc; ++c) {
      const Mesh part = extract_component(mesh, comp, c);
      const auto seams = seam_edges_from_uv(part);
      AtlasReport rep;
      INFO(f.path().filename().string() << " part " << c);
      const Atlas a = build_atlas(part, seams, AtlasOptions{}, &rep);
      require_valid(part, a);
      ++parts;
    }
    // The whole file at once (several parts in one atlas).
    const Atlas all = build_atlas(mesh, seam_edges_from_uv(mesh), AtlasOptions{}, nullptr);
    require_valid(mesh, all);
  }
  CHECK(parts > 0);
}

// --- the atlas as written: float32 UVs -------------------------------------
namespace {

// A disc fan whose rim has a "cap" between each two rim points: a rim vertex
// only delta (1e-9 .. 5e-8) outside the chord, so the cap triangle is valid in
// double but thinner than a float32 step once packed.
Shape capped_fan(int n) {
  Shape s;
  s.positions.push_back({0, 0, 0});
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    s.positions.push_back({std::cos(a), std::sin(a), 0});
  }
  for (int i = 0; i < n; ++i) {
    const Vec3& p = s.positions[1 + i];
    const Vec3& q = s.positions[1 + (i + 1) % n];
    const double delta = 1e-9 * (1 + (i * 7) % 50);
    const double a = 2 * M_PI * (i + 0.5) / n;
    const Vec3 m{0.5 * (p[0] + q[0]) + delta * std::cos(a), 0.5 * (p[1] + q[1]) + delta * std::sin(a), 0};
    s.positions.push_back(m);
    const int im = static_cast<int>(s.positions.size()) - 1;
    s.tris.push_back({0, 1 + i, im});
    s.tris.push_back({0, im, 1 + (i + 1) % n});
    s.tris.push_back({1 + i, im, 1 + (i + 1) % n});  // the cap
  }
  return s;
}

// A strip 1 long and 1e-8 wide, every triangle a cap, next to a unit square
// (a second part): packed beside or above the square, the strip's width is
// far below one float32 step there (2^-24 in [0.5, 1)).
Shape thin_strip_and_square(int n, double width = 1e-8) {
  Shape s = grid(4, 0);
  for (Vec3& p : s.positions) p[2] = 1;  // apart from the strip
  const int o = static_cast<int>(s.positions.size());
  for (int i = 0; i <= n; ++i) s.positions.push_back({double(i) / n, 0, 0});
  for (int i = 0; i < n; ++i) s.positions.push_back({(i + 0.5) / n, width, 0});
  auto b = [&](int i) { return o + n + 1 + i; };
  for (int i = 0; i < n; ++i) {
    s.tris.push_back({o + i, o + i + 1, b(i)});
    if (i + 1 < n) s.tris.push_back({o + i + 1, b(i + 1), b(i)});
  }
  return s;
}

// Every UV a float32 value; every triangle, on those values, counter-clockwise
// with an area far above zero in double and in float arithmetic.
void require_float_valid(const Atlas& a) {
  double lo[2] = {1, 1}, hi[2] = {0, 0};
  for (const auto& t : a.tri_uv)
    for (const Vec2& p : t)
      for (int d = 0; d < 2; ++d) {
        REQUIRE(static_cast<double>(static_cast<float>(p[d])) == p[d]);
        lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
      }
  const double diag2 = (hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]);
  for (size_t t = 0; t < a.tri_uv.size(); ++t) {
    const auto& u = a.tri_uv[t];
    const double ad = 0.5 * ((u[1][0] - u[0][0]) * (u[2][1] - u[0][1]) - (u[1][1] - u[0][1]) * (u[2][0] - u[0][0]));
    float f[3][2];
    for (int k = 0; k < 3; ++k) f[k][0] = static_cast<float>(u[k][0]), f[k][1] = static_cast<float>(u[k][1]);
    const float af = (f[1][0] - f[0][0]) * (f[2][1] - f[0][1]) - (f[1][1] - f[0][1]) * (f[2][0] - f[0][0]);
    INFO("triangle " << t << ": area " << ad);
    REQUIRE(ad > 1e-12 * diag2);
    REQUIRE(af > 0);
  }
}

// Writes the atlas as OBJ, reads it back as `seamgen eval` does (float32
// UVs) and returns its metrics.
UvMetrics round_trip(const InputMesh& in, const Mesh& m, const Atlas& a, const std::string& name) {
  const std::string path = temp_dir() + "/" + name + ".obj";
  {
    std::ofstream f(path, std::ios::binary);
    f << obj_with_uvs(in, m, a.tri_uv, a.tri_chart);
  }
  const Mesh back = build_mesh(load_mesh(path), BuildOptions{}, nullptr);
  REQUIRE(back.num_tris() == m.num_tris());
  return compute_metrics(back);
}

// The same with only the UVs read back: the vt lines parsed as float32
// (strtof) onto the mesh's own double positions, for shapes whose 3D slivers
// would not survive float32 positions themselves.
UvMetrics uv_round_trip(const InputMesh& in, const Mesh& m, const Atlas& a) {
  ObjWriteReport wrep;
  std::istringstream text(obj_with_uvs(in, m, a.tri_uv, a.tri_chart, &wrep));
  REQUIRE(wrep.split_polygons == 0);
  std::vector<Vec2> vt;
  std::vector<std::vector<int>> face_vt;
  std::string line;
  while (std::getline(text, line)) {
    if (line.rfind("vt ", 0) == 0) {
      char* end = nullptr;
      const float u = std::strtof(line.c_str() + 3, &end);
      const float v = std::strtof(end, nullptr);
      vt.push_back({u, v});
    } else if (line.rfind("f ", 0) == 0) {
      std::istringstream ls(line.substr(2));
      std::string tok;
      face_vt.emplace_back();
      while (ls >> tok) face_vt.back().push_back(std::stoi(tok.substr(tok.find('/') + 1)) - 1);
    }
  }
  REQUIRE(face_vt.size() == in.num_faces());
  Mesh back = m;
  back.tri_uv.assign(m.num_tris(), {});
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const int f = m.tri_input_face[t];
    for (int k = 0; k < 3; ++k) back.tri_uv[t][k] = vt.at(face_vt.at(f).at(m.tri_input_corner[t][k] - in.face_offsets[f]));
  }
  back.tri_has_uv.assign(m.num_tris(), 1);
  back.has_uv = true;
  return compute_metrics(back);
}

void require_round_trip_valid(const UvMetrics& r) {
  CHECK(r.faces_without_uv == 0);
  CHECK(r.zero_area_uv == 0);
  CHECK(r.flipped == 0);
  CHECK(r.overlap_pairs == 0);
  REQUIRE(r.valid());
}

}  // namespace

TEST_CASE("slivers valid in double stay valid as float32 UVs after the OBJ round trip", "[atlas][float]") {
  for (const bool strip : {false, true}) {
    INFO((strip ? "thin strip" : "capped fan"));
    const Shape s = strip ? thin_strip_and_square(100) : capped_fan(24);
    const InputMesh in = without_uvs(s);
    const Mesh m = build_mesh(in, BuildOptions{}, nullptr);
    REQUIRE(m.num_tris() == s.tris.size());
    AtlasReport rep;
    const Atlas a = build_atlas(m, {}, AtlasOptions{}, &rep);
    require_valid(m, a);
    // The shape does reproduce the problem: rounding alone breaks triangles.
    CHECK(rep.float_slivers > 0);
    CHECK(rep.float_moved_vertices > 0);
    CHECK(a.num_charts == (strip ? 2 : 1));
    require_float_valid(a);
    require_round_trip_valid(uv_round_trip(in, m, a));
  }
}

TEST_CASE("a planar grid needs no float32 repair", "[atlas][float]") {
  const Shape s = grid(6);
  const Mesh m = mesh_of(s);
  AtlasReport rep;
  const Atlas a = build_atlas(m, {}, AtlasOptions{}, &rep);
  CHECK(rep.float_slivers == 0);
  CHECK(rep.float_moved_vertices == 0);
  require_float_valid(a);
}

// Quaternius "Bob" (CC0, in the shared data folder when present): with its
// own UV seams, 4 zero-area and 1 flipped UV triangles once written as OBJ
// and read back as float32, before UVs were rounded and repaired inside
// build_atlas.
TEST_CASE("Quaternius Bob: the written atlas has no flipped or zero-area triangle", "[atlas][float]") {
  std::string path;
  const std::filesystem::path root = "/work/shared/data/quaternius-cc0";
  std::error_code ec;
  if (std::filesystem::exists(root, ec))
    for (auto it = std::filesystem::recursive_directory_iterator(root, ec);
         it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it->path().filename() == "Bob.obj") {
        path = it->path().string();
        break;
      }
    }
  if (path.empty()) {
    std::fprintf(stderr, "skipped: no Bob.obj under %s\n", root.c_str());
    std::_Exit(4);
  }
  const InputMesh in = load_mesh(path);
  const Mesh m = build_mesh(in, BuildOptions{}, nullptr);
  AtlasReport rep;
  const Atlas a = build_atlas(m, seam_edges_from_uv(m), AtlasOptions{}, &rep);
  require_valid(m, a);
  CHECK(rep.float_slivers > 0);
  require_float_valid(a);
  require_round_trip_valid(round_trip(in, m, a, "bob"));
}

// The real validation parts (hidden; run by hand when data/dataset exists):
//   build-atlas/tests/atlas/test_atlas "[.validation]"
// Prints the share of valid atlases, charts vs the artist's UV islands,
// stretch and time per part.
namespace {
// The atlas options `seamgen cut` uses by default.
AtlasOptions validation_options() {
  AtlasOptions o;
  o.pack_splits = api::CutOptions{}.pack_splits;
  return o;
}

void validation_run(bool artist_seams) {
  const std::string dir = std::string(SEAMGEN_SOURCE_DIR) + "/data/dataset";
  if (!std::filesystem::exists(dir)) {
    WARN("no data/dataset");
    return;
  }
  std::vector<std::string> files;
  for (const auto& f : std::filesystem::directory_iterator(dir))
    if (f.path().filename().string().rfind("samples-", 0) == 0) files.push_back(f.path().string());
  std::sort(files.begin(), files.end());
  size_t parts = 0, valid = 0, failed = 0, tris = 0;
  double charts = 0, islands = 0, mean_stretch = 0, max_stretch = 0, ms = 0, ms_max = 0;
  double util = 0, distortion = 0, angle = 0;
  size_t repaired = 0, added = 0, disk = 0, joins = 0, splits = 0, tutte = 0;
  size_t rt_valid = 0, rt_zero = 0, rt_flipped = 0, rt_overlaps = 0, rt_unmapped = 0, slivers = 0, moved = 0;
  std::vector<double> part_ms;
  for (const auto& path : files) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("\"split\":\"val\"") == std::string::npos) continue;
      const auto j = nlohmann::json::parse(line);
      if (j.value("split", "") != "val") continue;
      InputMesh im;
      for (const auto& p : j["positions"]) im.positions.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
      for (const auto& f : j["faces"]) im.add_face({f[0].get<int64_t>(), f[1].get<int64_t>(), f[2].get<int64_t>()});
      const Mesh m = build_mesh(im, BuildOptions{}, nullptr);
      std::vector<int> seams;
      int prev = -1;
      for (int t : j["tokens"].get<std::vector<int>>()) {
        if (t < kVertexToken) {
          prev = -1;
          continue;
        }
        const int v = m.input_to_vertex[t - kVertexToken];
        if (prev >= 0) {
          const int e = m.find_edge(prev, v);
          if (e >= 0) seams.push_back(e);
        }
        prev = v;
      }
      std::sort(seams.begin(), seams.end());
      seams.erase(std::unique(seams.begin(), seams.end()), seams.end());
      if (!artist_seams) seams.clear();
      ++parts;
      tris += m.num_tris();
      try {
        AtlasReport rep;
        // CPU time of this thread (the machine may be busy with other work).
        timespec c0{}, c1{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
        const Atlas a = build_atlas(m, seams, validation_options(), &rep);
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
        const double dt = (c1.tv_sec - c0.tv_sec) * 1e3 + (c1.tv_nsec - c0.tv_nsec) * 1e-6;
        ms += dt, ms_max = std::max(ms_max, dt);
        part_ms.push_back(dt);
        if (check_atlas(m, a).valid()) ++valid;
        // As written: the OBJ's vt digits read back as float32.
        const UvMetrics r = uv_round_trip(im, m, a);
        rt_valid += r.valid();
        rt_zero += r.zero_area_uv, rt_flipped += r.flipped, rt_overlaps += r.overlap_pairs;
        rt_unmapped += r.faces_without_uv;
        distortion += r.distortion, angle += r.angle_preservation;
        slivers += rep.float_slivers, moved += rep.float_moved_vertices;
        if (!r.valid()) std::printf("invalid after the float32 round trip: %s\n", j.value("id", "").c_str());
        charts += a.num_charts;
        islands += j.value("n_uv_islands", 0);
        mean_stretch += rep.mean_area_stretch;
        max_stretch = std::max(max_stretch, rep.max_area_stretch);
        util += rep.utilisation;
        const size_t add = rep.added_disk_edges + rep.added_boundary_edges + rep.added_stretch_edges;
        added += add;
        disk += rep.added_disk_edges, joins += rep.added_boundary_edges;
        splits += rep.split_charts, tutte += rep.tutte_fallbacks;
        repaired += add > 0;
      } catch (const std::exception& e) {
        ++failed;
        std::printf("failed: %s: %s\n", j.value("id", "").c_str(), e.what());
      }
    }
  }
  auto median_ms = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "%s\nvalidation parts: %zu (%zu triangles), valid %zu (%.2f%%), failed %zu\n"
      "charts/part %.2f vs artist islands/part %.2f; parts repaired %zu, added edges %zu\n"
      "area stretch: mean of part means %.4f, max %.3f; utilisation mean %.3f\n"
      "CPU time: %.3f ms/part mean, %.3f median, %.3f max\n"
      "added edges by cause: disk %zu, boundary joins %zu, stretch/overlap splits %zu (%zu splits); Tutte starts %zu\n",
      artist_seams ? "artist seams" : "no seams (every part cut open by make_disk)", parts, tris, valid, parts ? 100.0 * valid / parts : 0.0, failed, charts / std::max<size_t>(parts, 1),
      islands / std::max<size_t>(parts, 1), repaired, added, mean_stretch / std::max<size_t>(parts, 1),
      max_stretch, util / std::max<size_t>(parts, 1), ms / std::max<size_t>(parts, 1), median_ms(part_ms), ms_max, disk, joins,
      added - disk - joins, splits, tutte);
  const double np = static_cast<double>(std::max<size_t>(parts, 1));
  std::printf(
      "as written (OBJ vt read back as float32): valid %zu of %zu; zero-area %zu, flipped %zu, overlapping pairs %zu, "
      "unmapped %zu\n"
      "distortion mean %.4f, angle preservation mean %.4f; slivers repaired %zu (%zu vertices moved)\n",
      rt_valid, parts, rt_zero, rt_flipped, rt_overlaps, rt_unmapped, distortion / np, angle / np, slivers, moved);
  CHECK(failed == 0);
  CHECK(valid == parts);
  CHECK(rt_valid == parts);
}
}  // namespace

TEST_CASE("validation parts: atlas statistics", "[.validation]") { validation_run(true); }
TEST_CASE("validation parts without seams: atlas statistics", "[.validation]") { validation_run(false); }

namespace {

// Every overlapping pair by testing all pairs (the definition).
std::set<std::pair<int, int>> brute_overlaps(const std::vector<std::array<Vec2, 3>>& t) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& x : t)
    for (const Vec2& p : x)
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  const double tol = 1e-9 * std::max(hi[0] - lo[0], hi[1] - lo[1]);
  std::set<std::pair<int, int>> s;
  for (size_t i = 0; i < t.size(); ++i)
    for (size_t j = i + 1; j < t.size(); ++j)
      if (atlas_detail::separation(t[i], t[j]) < -tol) s.insert({static_cast<int>(i), static_cast<int>(j)});
  return s;
}

std::set<std::pair<int, int>> fast_overlaps(const std::vector<std::array<Vec2, 3>>& t) {
  std::vector<std::pair<int, int>> v;
  const size_t n = atlas_detail::overlapping_pairs(t, ~size_t{0}, &v);
  const std::set<std::pair<int, int>> s(v.begin(), v.end());
  CHECK(s.size() == n);  // each pair once
  return s;
}

// A fan of m triangles around c (counter-clockwise), radius r.
void add_fan(std::vector<std::array<Vec2, 3>>& t, Vec2 c, double r, int m, double turn = 2 * M_PI) {
  for (int k = 0; k < m; ++k) {
    const double a = turn * k / m, b = turn * (k + 1) / m;
    t.push_back({c, Vec2{c[0] + r * std::cos(a), c[1] + r * std::sin(a)}, Vec2{c[0] + r * std::cos(b), c[1] + r * std::sin(b)}});
  }
}

}  // namespace

TEST_CASE("overlapping_pairs finds exactly the pairs a test of all pairs finds", "[atlas][check][overlap]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  SECTION("random small triangles") {
    std::vector<std::array<Vec2, 3>> t;
    for (int i = 0; i < 400; ++i) {
      const Vec2 c{u(rng), u(rng)};
      const double s = 0.08 * u(rng);
      t.push_back({c, Vec2{c[0] + s * u(rng), c[1] + s * (u(rng) - 0.5)}, Vec2{c[0] - s * u(rng), c[1] + s * u(rng)}});
    }
    const auto want = brute_overlaps(t);
    CHECK(want.size() > 10);
    CHECK(fast_overlaps(t) == want);
  }
  SECTION("long slivers") {
    std::vector<std::array<Vec2, 3>> t;
    for (int i = 0; i < 300; ++i) {
      const Vec2 a{u(rng), u(rng)}, b{u(rng), u(rng)};
      t.push_back({a, b, Vec2{b[0] + 1e-3 * u(rng), b[1] + 1e-3}});
    }
    CHECK(fast_overlaps(t) == brute_overlaps(t));
  }
  SECTION("a valid fan of 2000 slivers has none, and a torn one exactly its overlaps") {
    std::vector<std::array<Vec2, 3>> t;
    add_fan(t, {0.5, 0.5}, 0.5, 2000);
    CHECK(fast_overlaps(t).empty());
    CHECK(brute_overlaps(t).empty());
    // Fold three members back over their neighbours, and add triangles
    // that cross the fan away from its hub.
    for (int k : {10, 700, 1999}) std::swap(t[k][1], t[k][2]);
    t[500][2] = {0.5 + 0.5 * std::cos(2 * M_PI * 530 / 2000), 0.5 + 0.5 * std::sin(2 * M_PI * 530 / 2000)};
    t.push_back({Vec2{0.7, 0.7}, Vec2{0.8, 0.7}, Vec2{0.75, 0.8}});
    t.push_back({Vec2{0.1, 0.45}, Vec2{0.2, 0.45}, Vec2{0.15, 0.55}});
    const auto want = brute_overlaps(t);
    CHECK(want.size() > 30);
    CHECK(fast_overlaps(t) == want);
  }
  SECTION("several hubs side by side, sharing rim points") {
    std::vector<std::array<Vec2, 3>> t;
    add_fan(t, {0.25, 0.5}, 0.25, 64);
    add_fan(t, {0.75, 0.5}, 0.25, 64);
    add_fan(t, {0.5, 0.5}, 0.1, 40);  // over both
    const auto want = brute_overlaps(t);
    CHECK(!want.empty());
    CHECK(fast_overlaps(t) == want);
  }
}

TEST_CASE("the validity check of a 20,000-triangle fan takes well under a second", "[atlas][check][overlap]") {
  std::vector<std::array<Vec2, 3>> t;
  add_fan(t, {0.5, 0.5}, 0.5, 20000);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(atlas_detail::overlapping_pairs(t, ~size_t{0}) == 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#if !defined(__SANITIZE_ADDRESS__)  // the sanitizer build's -O1 + checks: correctness only
  // 0.2 s on the 2-core development machine; testing every pair of
  // overlapping bounding boxes took over 5 s.
  CHECK(s < 2.0);
#else
  (void)s;
#endif
}

TEST_CASE("packing boxes of large hulls (rotating calipers) match the per-edge scan", "[atlas][pack]") {
  // The box of each candidate rotation, against the best box found by
  // scanning every point for every hull edge (what small hulls use).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  auto box_at = [](const std::vector<Vec2>& hull, double ang) {
    const double cs = std::cos(ang), sn = std::sin(ang);
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (const Vec2& p0 : hull) {
      const Vec2 p{cs * p0[0] - sn * p0[1], sn * p0[0] + cs * p0[1]};
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    }
    return Vec2{hi[0] - lo[0], hi[1] - lo[1]};
  };
  for (int h : {65, 100, 400, 3000}) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<Vec2> pts;
      const double ax = 0.2 + u(rng), ay = 0.2 + u(rng), tilt = u(rng) * M_PI;
      for (int i = 0; i < 4 * h; ++i) {
        const double a = 2 * M_PI * u(rng), r = trial % 2 ? 1.0 : 1 - 1e-4 * u(rng);
        const double x = ax * r * std::cos(a), y = ay * r * std::sin(a);
        pts.push_back({x * std::cos(tilt) - y * std::sin(tilt), x * std::sin(tilt) + y * std::cos(tilt)});
      }
      const auto hull = atlas_detail::convex_hull(pts);
      REQUIRE(hull.size() > 64);
      double best_area = 1e300, best_side = 1e300;
      for (size_t i = 0; i < hull.size(); ++i) {
        const Vec2 &a = hull[i], &b = hull[(i + 1) % hull.size()];
        const Vec2 wh = box_at(hull, -std::atan2(b[1] - a[1], b[0] - a[0]));
        best_area = std::min(best_area, wh[0] * wh[1]);
        best_side = std::min(best_side, std::max(wh[0], wh[1]));
      }
      const auto angles = atlas_detail::candidate_rotations(hull);
      const Vec2 first = box_at(hull, angles[0]);
      CHECK(first[0] * first[1] <= best_area * (1 + 1e-9));
      double side = std::max(first[0], first[1]);
      for (double a : angles) side = std::min(side, std::max(box_at(hull, a)[0], box_at(hull, a)[1]));
      CHECK(side <= best_side * (1 + 1e-9));
    }
  }
}

TEST_CASE("a 20,000-corner disk without seams flattens into one valid chart quickly", "[atlas][limits]") {
  const int n = 20000;
  InputMesh in;
  for (int i = 0; i < n; ++i) in.positions.push_back({std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0});
  std::vector<int64_t> poly(n);
  for (int i = 0; i < n; ++i) poly[i] = i;
  in.add_face(poly);
  RepairReport rep;
  const Mesh m = build_mesh(in, {}, &rep);
  REQUIRE(m.num_tris() == static_cast<size_t>(n - 2));
  const auto t0 = std::chrono::steady_clock::now();
  AtlasReport ar;
  const Atlas a = build_atlas(m, {}, {}, &ar);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(ar.charts == 1);
  CHECK(a.tri_uv.size() == m.num_tris());
  Mesh uvd = m;
  uvd.tri_uv = a.tri_uv;
  uvd.tri_has_uv.assign(m.num_tris(), 1);
  uvd.has_uv = true;
  const UvMetrics r = compute_metrics(uvd);
  CHECK(r.valid());
  CHECK(r.charts == 1);
#if !defined(__SANITIZE_ADDRESS__)
  // 0.3 s on the 2-core development machine (8 s before the single-hub
  // overlap shortcut and the calipers).
  CHECK(s < 3.0);
#else
  (void)s;
#endif
}

TEST_CASE("merge_slivers joins a comb strip back into its neighbour, never across kept seams", "[atlas][slivers]") {
  // A flat 30 x 4 strip of quads; the seam along its bottom row cuts off a
  // 30 x 1 sliver (3D compactness 4 pi 30 / 62^2 = 0.098).
  const int W = 30, H = 4;
  const Mesh m = mesh_of(flat_quads(W, H));
  auto id = [&](int i, int j) { return j * (W + 1) + i; };
  std::vector<int> seams;
  for (int i = 0; i < W; ++i) seams.push_back(m.find_edge(id(i, 1), id(i + 1, 1)));
  for (int e : seams) REQUIRE(e >= 0);
  AtlasOptions off;
  AtlasReport r0;
  const Atlas a0 = build_atlas(m, seams, off, &r0);
  CHECK(a0.num_charts == 2);
  CHECK(r0.merged_slivers == 0);
  AtlasOptions on;
  on.merge_slivers = 0.1;
  AtlasReport r1;
  const Atlas a1 = build_atlas(m, seams, on, &r1);
  CHECK(a1.num_charts == 1);
  CHECK(r1.merged_slivers == 1);
  CHECK(r1.removed_seam_edges == W);
  CHECK(a1.seam_edges.empty());
  CHECK(check_atlas(m, a1).valid());
  // Below the threshold only: at 0.05 the strip (0.098) stays.
  AtlasOptions low = on;
  low.merge_slivers = 0.05;
  CHECK(build_atlas(m, seams, low, nullptr).num_charts == 2);
  // Kept seams are never removed.
  AtlasOptions kept = on;
  kept.keep_edges = seams;
  AtlasReport r2;
  CHECK(build_atlas(m, seams, kept, &r2).num_charts == 2);
  CHECK(r2.merged_slivers == 0);
}

namespace {

// A flat ring sector in z = 0: radii r0 to r1, `deg` degrees in n quads
// (two triangles each); one strip, a disk.
// A planar ring sector of n quads between radii r0 and r1 over deg degrees;
// its outer side turned `slant` degrees further (every quad, and so both
// ends, cut across at a slant).
Shape ring_sector(double r0, double r1, double deg, int n, double slant = 0) {
  Shape s;
  for (int i = 0; i <= n; ++i) {
    const double a = deg * M_PI / 180 * i / n, b = a + slant * M_PI / 180;
    s.positions.push_back({r0 * std::cos(a), r0 * std::sin(a), 0.0});
    s.positions.push_back({r1 * std::cos(b), r1 * std::sin(b), 0.0});
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1, c = 2 * i + 3, d = 2 * i + 2;
    s.tris.push_back({a, b, c});
    s.tris.push_back({a, c, d});
  }
  return s;
}

// The one chart of an atlas of a single-chart shape, as `seamgen eval` sees it.
ChartMetrics only_chart(const Shape& s, const Mesh& m, const Atlas& a) {
  const UvMetrics r = uv_round_trip(without_uvs(s), m, a);
  REQUIRE(r.valid());
  REQUIRE(r.per_chart.size() == 1);
  return r.per_chart[0];
}

}  // namespace

TEST_CASE("straighten_strips lays a bent strip out straight, a strongly bent one stays", "[atlas][strips]") {
  // A thin ring sector (a trim around a round lid, cut open) flattens
  // isometrically into an arc: a comb by the metric (thin, far from its box).
  const Shape ring = ring_sector(1.0, 1.06, 180, 32);
  const Mesh m = mesh_of(ring);
  AtlasOptions off;
  off.straighten_strips = false;
  AtlasReport r0;
  const Atlas a0 = build_atlas(m, {}, off, &r0);
  REQUIRE(a0.num_charts == 1);
  CHECK(r0.straightened_strips == 0);
  const ChartMetrics c0 = only_chart(ring, m, a0);
  CHECK(c0.convexity < 0.5);
  CHECK(c0.comb);
  // The default lays it on a rectangle: convex, its own box, no comb; the
  // texel density stays within a few percent (the sides are π and 1.06 π
  // long, laid at their mean).
  AtlasOptions on;
  REQUIRE(on.straighten_strips);
  AtlasReport r1;
  const Atlas a1 = build_atlas(m, {}, on, &r1);
  REQUIRE(a1.num_charts == 1);
  CHECK(r1.straightened_strips == 1);
  CHECK(check_atlas(m, a1).valid());
  CHECK(r1.max_area_stretch < 1.1);
  const ChartMetrics c1 = only_chart(ring, m, a1);
  CHECK(c1.convexity > 0.98);
  CHECK(c1.rectangularity > 0.98);
  CHECK_FALSE(c1.comb);
  CHECK(c1.compactness < 0.1);  // still a thin strip
  // The seams do not change, only the layout.
  CHECK(a1.seam_edges == a0.seam_edges);

  // A thick half ring (sides π and 2π long) would stretch its inner side
  // 1.5× and compress the outer 0.75×: over the conformal bound, it keeps
  // its isometric arc.
  const Shape thick = ring_sector(1.0, 2.0, 180, 24);
  const Mesh mt = mesh_of(thick);
  AtlasReport r2;
  const Atlas a2 = build_atlas(mt, {}, on, &r2);
  CHECK(r2.straightened_strips == 0);
  CHECK(a2.num_charts == 1);
  CHECK(only_chart(thick, mt, a2).convexity < 0.9);

  // Cut across at a slant (the outer side 3.5 degrees on: the ends meet the
  // sides at about 57 and 123 degrees): forced onto a rectangle its ends
  // shear it over the conformal bound (mean σ1/σ2 1.35), so it is laid on
  // the parallelogram its ends make (1.21): straight, and no comb.
  const Shape slanted = ring_sector(1.0, 1.1, 180, 12, 3.5);
  const Mesh ms = mesh_of(slanted);
  AtlasReport r4;
  const Atlas a4 = build_atlas(ms, {}, on, &r4);
  REQUIRE(a4.num_charts == 1);
  CHECK(r4.straightened_strips == 1);
  CHECK(check_atlas(ms, a4).valid());
  const ChartMetrics c4 = only_chart(slanted, ms, a4);
  INFO("convexity " << c4.convexity << " rectangularity " << c4.rectangularity << " stretch " << r4.max_area_stretch);
  CHECK(c4.convexity > 0.95);
  CHECK_FALSE(c4.comb);

  // A strip that is already straight is left as it is: byte-identical UVs.
  const Shape flat = flat_quads(12, 1);
  const Mesh mf = mesh_of(flat);
  AtlasReport r3;
  const Atlas f_on = build_atlas(mf, {}, on, &r3);
  CHECK(r3.straightened_strips == 0);
  CHECK(f_on.tri_uv == build_atlas(mf, {}, off, nullptr).tri_uv);
}

TEST_CASE("merge_tiny joins a lone triangle or quad the seams cut out back into the surface", "[atlas][slivers]") {
  // A flat 6 x 4 grid of quads; seams cut one corner triangle and one
  // border quad (two triangles) out of it, so that the rest stays a disk.
  const int W = 6, H = 4;
  const Mesh m = mesh_of(flat_quads(W, H));
  auto id = [&](int i, int j) { return j * (W + 1) + i; };
  const std::vector<int> lone = {m.find_edge(id(1, 0), id(1, 1)), m.find_edge(id(0, 0), id(1, 1))};
  const std::vector<int> quad = {m.find_edge(id(5, 1), id(6, 1)), m.find_edge(id(5, 2), id(6, 2)),
                                 m.find_edge(id(5, 1), id(5, 2))};
  std::vector<int> seams = lone;
  seams.insert(seams.end(), quad.begin(), quad.end());
  for (int e : seams) REQUIRE(e >= 0);
  // The default joins the lone triangle (1 triangle) but not the quad (2).
  AtlasOptions def;
  REQUIRE(def.merge_tiny == 1);
  AtlasReport r1;
  const Atlas a1 = build_atlas(m, seams, def, &r1);
  CHECK(a1.num_charts == 2);
  CHECK(r1.merged_tiny == 1);
  CHECK(r1.merged_slivers == 0);
  CHECK(r1.removed_seam_edges == 2);
  CHECK(a1.seam_edges.size() == quad.size());
  CHECK(check_atlas(m, a1).valid());
  // Off: three charts; at 2 the quad goes too.
  AtlasOptions off;
  off.merge_tiny = 0;
  AtlasReport r0;
  CHECK(build_atlas(m, seams, off, &r0).num_charts == 3);
  CHECK(r0.merged_tiny == 0);
  AtlasOptions two;
  two.merge_tiny = 2;
  AtlasReport r2;
  const Atlas a2 = build_atlas(m, seams, two, &r2);
  CHECK(a2.num_charts == 1);
  CHECK(r2.merged_tiny == 2);
  CHECK(a2.seam_edges.empty());
  // Kept seams stay: the lone triangle is kept apart.
  AtlasOptions kept;
  kept.keep_edges = lone;
  CHECK(build_atlas(m, seams, kept, nullptr).num_charts == 3);
  // A part that is one triangle has no neighbour: it stays one chart.
  Shape one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.tris = {{0, 1, 2}};
  const Mesh m1 = mesh_of(one);
  AtlasReport r3;
  const Atlas a3 = build_atlas(m1, {}, def, &r3);
  CHECK(a3.num_charts == 1);
  CHECK(r3.merged_tiny == 0);
  CHECK(check_atlas(m1, a3).valid());
}

TEST_CASE("merge_slivers never makes a tube: a band cut in two along two lines stays two", "[atlas][slivers]") {
  // A thin cylinder band (circumference 2 pi, height 0.1) cut along two
  // vertical lines: two long thin disks whose union would be a tube.
  const int N = 24;
  Shape s;
  for (int j = 0; j <= 1; ++j)
    for (int k = 0; k < N; ++k) {
      const double a = 2 * M_PI * k / N;
      s.positions.push_back({std::cos(a), 0.1 * j, std::sin(a)});
    }
  auto id = [&](int k, int j) { return j * N + (k % N); };
  for (int k = 0; k < N; ++k) {
    s.tris.push_back({id(k, 0), id(k, 1), id(k + 1, 1)});
    s.tris.push_back({id(k, 0), id(k + 1, 1), id(k + 1, 0)});
  }
  const Mesh m = mesh_of(s);
  const std::vector<int> seams = {m.find_edge(id(0, 0), id(0, 1)), m.find_edge(id(N / 2, 0), id(N / 2, 1))};
  for (int e : seams) REQUIRE(e >= 0);
  AtlasOptions on;
  on.merge_slivers = 0.2;
  AtlasReport r;
  const Atlas a = build_atlas(m, seams, on, &r);
  CHECK(r.merged_slivers == 0);
  CHECK(a.num_charts == 2);
  CHECK(check_atlas(m, a).valid());
}

TEST_CASE("pack_splits cuts a square tube across its length when its creases run along it", "[atlas][pack]") {
  // An open 10 x 1 x 1 square tube cut open along one lengthwise line: one
  // 10 x 4 chart that spans the square. Split as a stretch split, the two
  // fronts stall at the four lengthwise creases and the halves stay nearly
  // as long as the chart, which does not pay; cut straight across its length
  // in UV, the halves are two 5 x 4 charts that stack into 5 x 8 (1.56
  // times the UV area).
  const int L = 10;
  const double ring[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  Shape s;
  for (int i = 0; i <= L; ++i)
    for (const auto& q : ring) s.positions.push_back({double(i), q[0], q[1]});
  auto id = [&](int i, int k) { return i * 4 + k % 4; };
  for (int i = 0; i < L; ++i)
    for (int k = 0; k < 4; ++k) {
      s.tris.push_back({id(i, k), id(i + 1, k), id(i + 1, k + 1)});
      s.tris.push_back({id(i, k), id(i + 1, k + 1), id(i, k + 1)});
    }
  const Mesh m = mesh_of(s);
  std::vector<int> seams;
  for (int i = 0; i < L; ++i) seams.push_back(m.find_edge(id(i, 0), id(i + 1, 0)));
  for (int e : seams) REQUIRE(e >= 0);
  std::sort(seams.begin(), seams.end());
  AtlasReport r0;
  const Atlas a0 = build_atlas(m, seams, AtlasOptions{}, &r0);
  REQUIRE(a0.num_charts == 1);
  AtlasOptions on;
  on.pack_splits = 1;
  AtlasReport r1;
  const Atlas a1 = build_atlas(m, seams, on, &r1);
  require_valid(m, a1);
  CHECK(a1.num_charts == 2);
  CHECK(r1.pack_split_charts == 1);
  CHECK(r1.utilisation > 1.5 * r0.utilisation);
  CHECK(r1.added_pack_edges == 4);  // one ring of four edges
  // The added edges go round the tube within one ring of quads (x from c to
  // c + 1), not along it.
  std::vector<int> added;
  std::set_difference(a1.seam_edges.begin(), a1.seam_edges.end(), seams.begin(), seams.end(),
                      std::back_inserter(added));
  REQUIRE(!added.empty());
  CHECK(static_cast<int>(added.size()) == r1.added_pack_edges);
  double lo = 1e300, hi = -1e300;
  for (int e : added)
    for (int v : m.edges[e]) lo = std::min(lo, m.positions[v][0]), hi = std::max(hi, m.positions[v][0]);
  CHECK(hi - lo <= 1.0);
  CHECK(lo > 0);
  CHECK(hi < L);
}

TEST_CASE("rotate_charts off keeps a chart in its smallest box's orientation", "[atlas][pack]") {
  // A flat 20 x 1 strip with one end cut at 45 degrees, not split for
  // packing: with turns allowed it lies tilted towards the square's diagonal
  // (the box along its slanted end is the most square one and fits a larger
  // scale); without, its sides stay along u and v.
  Shape s = flat_quads(20, 1);
  s.positions[1 * 21 + 20][0] = 19;  // vertex (20, 1) moved to (19, 1)
  const Mesh m = mesh_of(s);
  auto aspect = [&](const Atlas& a) {  // shorter over longer side of the UV bounding box
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (const auto& t : a.tri_uv)
      for (const Vec2& p : t)
        for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    const double w = hi[0] - lo[0], h = hi[1] - lo[1];
    return std::min(w, h) / std::max(w, h);
  };
  AtlasOptions on;
  on.pack_splits = 0;
  AtlasReport r_on;
  const Atlas tilted = build_atlas(m, {}, on, &r_on);
  require_valid(m, tilted);
  CHECK(aspect(tilted) > 0.5);
  AtlasOptions off = on;
  off.rotate_charts = false;
  AtlasReport r_off;
  const Atlas straight = build_atlas(m, {}, off, &r_off);
  require_valid(m, straight);
  CHECK(aspect(straight) < 0.1);
  CHECK(r_off.uv_scale < r_on.uv_scale);  // the tilt bought texel density
}

TEST_CASE("split_across cuts at the cheapest crease near the middle", "[atlas][pack]") {
  // A 12 x 1 strip of unit quads folded 90 degrees at x = 5, with its
  // unfolded coordinates as the UVs: cut straight across its length it is
  // split at the fold (x = 5, within the middle third), not at x = 6.
  const int W = 12, F = 5;
  Shape s;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= W; ++i)
      s.positions.push_back(i <= F ? Vec3{double(i), double(j), 0.0} : Vec3{double(F), double(j), double(i - F)});
  auto id = [&](int i, int j) { return j * (W + 1) + i; };
  for (int i = 0; i < W; ++i) {
    s.tris.push_back({id(i, 0), id(i + 1, 0), id(i + 1, 1)});
    s.tris.push_back({id(i, 0), id(i + 1, 1), id(i, 1)});
  }
  const Mesh m = mesh_of(s);
  std::vector<int> all(m.num_tris());
  std::iota(all.begin(), all.end(), 0);
  const atlas_detail::ChartMesh c = atlas_detail::build_chart(m, std::vector<uint8_t>(m.edges.size(), 0), all);
  std::vector<Vec2> uv(c.nv());
  for (size_t v = 0; v < c.nv(); ++v) {
    const Vec3& p = m.positions[c.vert_global[v]];
    uv[v] = {p[0] + p[2], p[1]};  // unfolded: x + z along the strip
  }
  const auto [a, b] = atlas_detail::split_across(c, uv);
  REQUIRE(a.size() + b.size() == m.num_tris());
  auto along = [&](int t) {  // the triangle's centroid along the unfolded strip
    double x = 0;
    for (int v : m.tris[t]) x += (m.positions[v][0] + m.positions[v][2]) / 3;
    return x;
  };
  for (int t : a) CHECK(along(t) < F);
  for (int t : b) CHECK(along(t) > F);
  CHECK(a.size() == 2 * F);
}

TEST_CASE("pack_splits cuts a strip that spans the square, along its fold, while that pays", "[atlas][pack]") {
  // A 12 x 1 strip of unit quads folded 90 degrees at x = 6: developable, so
  // it flattens into one 12 x 1 chart that spans the square and leaves most
  // of it empty (UV area 1/12 at most).
  const int W = 12;
  Shape s;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= W; ++i)
      s.positions.push_back(i <= W / 2 ? Vec3{double(i), double(j), 0.0} : Vec3{W / 2.0, double(j), double(i - W / 2)});
  auto id = [&](int i, int j) { return j * (W + 1) + i; };
  for (int i = 0; i < W; ++i) {
    s.tris.push_back({id(i, 0), id(i + 1, 0), id(i + 1, 1)});
    s.tris.push_back({id(i, 0), id(i + 1, 1), id(i, 1)});
  }
  const Mesh m = mesh_of(s);
  AtlasReport r0;
  const Atlas a0 = build_atlas(m, {}, AtlasOptions{}, &r0);
  REQUIRE(a0.num_charts == 1);
  CHECK(r0.pack_split_charts == 0);
  CHECK(r0.utilisation < 1.0 / 12);

  AtlasOptions on;
  on.pack_splits = 1;
  AtlasReport r1;
  const Atlas a1 = build_atlas(m, {}, on, &r1);
  require_valid(m, a1);
  CHECK(a1.num_charts == 2);
  CHECK(r1.pack_split_charts == 1);
  CHECK(r1.added_pack_edges == 1);
  // The split runs along the fold (a crease is cheap to cut), not across a
  // flat quad.
  CHECK(a1.seam_edges == std::vector<int>{m.find_edge(id(W / 2, 0), id(W / 2, 1))});
  CHECK(r1.utilisation > 2.5 * r0.utilisation);

  // More rounds go on while each pays 10% per added chart, and stop: four
  // 3 x 1 strips fill the square far better than one; eight would not pay.
  on.pack_splits = 8;
  AtlasReport r8;
  const Atlas a8 = build_atlas(m, {}, on, &r8);
  require_valid(m, a8);
  CHECK(a8.num_charts >= 4);
  CHECK(a8.num_charts < 8);
  CHECK(r8.pack_split_charts == a8.num_charts - 1);
  CHECK(r8.utilisation > 0.4);
  CHECK(std::count_if(r8.notes.begin(), r8.notes.end(),
                      [](const std::string& n) { return n.find("spanned the square") != std::string::npos; }) >= 2);

  // Never across forbidden edges, and not at a fixed texel density.
  AtlasOptions forbid = on;
  for (size_t e = 0; e < m.edges.size(); ++e)
    if (!m.is_boundary_edge(static_cast<int>(e))) forbid.forbid_edges.push_back(static_cast<int>(e));
  AtlasReport rf;
  CHECK(build_atlas(m, {}, forbid, &rf).num_charts == 1);
  CHECK(rf.pack_split_charts == 0);
  AtlasOptions fixed = on;
  fixed.uv_scale = r0.uv_scale;
  AtlasReport rs;
  CHECK(build_atlas(m, {}, fixed, &rs).num_charts == 1);
  CHECK(rs.pack_split_charts == 0);
}

namespace {

// pack_bitmap's charts placed: point p of chart c at placement (x, y,
// quarter q) and scale s is (x, y) + s · p turned q quarter turns
// counter-clockwise inside the chart's box.
std::vector<std::array<Vec2, 3>> placed(const std::vector<std::vector<std::array<Vec2, 3>>>& charts,
                                        const std::vector<Vec2>& box, const std::vector<atlas_detail::Placement>& pl,
                                        double s, std::vector<int>* chart_of = nullptr) {
  std::vector<std::array<Vec2, 3>> out;
  for (size_t c = 0; c < charts.size(); ++c)
    for (const auto& t : charts[c]) {
      std::array<Vec2, 3> u;
      for (int k = 0; k < 3; ++k) {
        const Vec2 p = t[k], sz = box[c];
        Vec2 q = p;
        switch (pl[c].quarter & 3) {
          case 1: q = {sz[1] - p[1], p[0]}; break;
          case 2: q = {sz[0] - p[0], sz[1] - p[1]}; break;
          case 3: q = {p[1], sz[0] - p[0]}; break;
          default: break;
        }
        u[k] = {pl[c].x + s * q[0], pl[c].y + s * q[1]};
      }
      out.push_back(u);
      if (chart_of) chart_of->push_back(static_cast<int>(c));
    }
  return out;
}

// Euclidean distance between two triangles that do not overlap: the least
// distance between an edge of one and an edge of the other.
double tri_distance(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b) {
  auto point_seg = [](const Vec2& p, const Vec2& u, const Vec2& v) {
    const double dx = v[0] - u[0], dy = v[1] - u[1], l2 = dx * dx + dy * dy;
    double t = l2 > 0 ? ((p[0] - u[0]) * dx + (p[1] - u[1]) * dy) / l2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p[0] - u[0] - t * dx, p[1] - u[1] - t * dy);
  };
  double d = 1e300;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      d = std::min(d, point_seg(a[i], b[j], b[(j + 1) % 3]));
      d = std::min(d, point_seg(b[j], a[i], a[(i + 1) % 3]));
    }
  return d;
}

}  // namespace

TEST_CASE("pack_bitmap on 128², 256² and 512² grids: charts apart by the margin, inside the square",
          "[atlas][pack]") {
  // 120 charts: right triangles and two-triangle quads of varied sizes, so
  // that the packing interlocks turned triangles and fills gaps.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> len(0.2, 1.0);
  std::vector<std::vector<std::array<Vec2, 3>>> charts;
  std::vector<Vec2> box;
  for (int i = 0; i < 120; ++i) {
    const double w = len(rng), h = len(rng);
    if (i % 3 == 0) charts.push_back({{Vec2{0, 0}, Vec2{w, 0}, Vec2{w, h}}, {Vec2{0, 0}, Vec2{w, h}, Vec2{0, h}}});
    else charts.push_back({{Vec2{0, 0}, Vec2{w, 0}, Vec2{0, h}}});
    box.push_back({w, h});
  }
  std::vector<std::vector<Vec2>> sizes;
  for (const Vec2& b : box) sizes.push_back({b});
  const double margin = 0.005;
  std::vector<atlas_detail::Placement> rect;
  const double s_rect = atlas_detail::pack_rectangles(sizes, margin, true, rect);
  REQUIRE(s_rect > 0);
  std::map<int, double> scale;
  for (int cells : {128, 256, 512}) {
    INFO(cells << "² cells");
    std::vector<atlas_detail::Placement> pl;
    const double s = atlas_detail::pack_bitmap(charts, box, s_rect, margin, true, pl, cells);
    REQUIRE(s > s_rect);  // beats the boxes
    scale[cells] = s;
    std::vector<int> chart_of;
    const auto t = placed(charts, box, pl, s, &chart_of);
    for (const auto& x : t)
      for (const Vec2& p : x)
        for (int d = 0; d < 2; ++d) {
          CHECK(p[d] >= margin - 1e-12);
          CHECK(p[d] <= 1 - margin + 1e-12);
        }
    // Triangles of different charts do not overlap and keep the margin
    // (each chart's cells are those within margin / 2 of it, L∞).
    int overlapping = 0, close = 0;
    double closest = 1e300;
    for (size_t i = 0; i < t.size(); ++i)
      for (size_t j = i + 1; j < t.size(); ++j) {
        if (chart_of[i] == chart_of[j]) continue;
        if (atlas_detail::separation(t[i], t[j]) <= 0) {
          ++overlapping;
          continue;
        }
        const double dist = tri_distance(t[i], t[j]);
        closest = std::min(closest, dist);
        if (dist < margin * (1 - 1e-9)) ++close;
      }
    INFO("closest charts " << closest);
    CHECK(overlapping == 0);
    CHECK(close == 0);
  }
  // Finer cells waste less around small charts.
  CHECK(scale[256] > scale[128]);
  CHECK(scale[512] > scale[256]);
  // A capped search stops at the cap.
  std::vector<atlas_detail::Placement> pl;
  const double capped = atlas_detail::pack_bitmap(charts, box, s_rect, margin, true, pl, 256, 1.05, 6);
  CHECK(capped > s_rect);
  CHECK(capped <= 1.05 * s_rect);
}

TEST_CASE("split_chart cuts a flat strip straight across, not along a staircase", "[atlas][pack]") {
  // A flat 16 x 6 strip of unit quads, each two triangles with the same
  // diagonal: the split between its two far ends goes across it. The
  // shortest edge path between the cut's two boundary ends is a column of
  // six unit edges; a level set of the distance key over the triangles
  // steps over diagonals. The cut is straightened onto that column.
  const int W = 16, H = 6;
  const Mesh m = mesh_of(flat_quads(W, H));
  std::vector<int> all(m.num_tris());
  std::iota(all.begin(), all.end(), 0);
  const atlas_detail::ChartMesh c = atlas_detail::build_chart(m, std::vector<uint8_t>(m.edges.size(), 0), all);
  const auto [a, b] = atlas_detail::split_chart(c);
  REQUIRE(a.size() + b.size() == m.num_tris());
  std::vector<int> side(m.num_tris(), -1);
  for (int t : a) side[t] = 0;
  for (int t : b) side[t] = 1;
  double cut_length = 0;
  std::set<double> xs;
  for (size_t e = 0; e < m.edges.size(); ++e) {
    const auto& et = m.edge_tris[e];
    if (et[1] < 0 || side[et[0]] == side[et[1]]) continue;
    const Vec3 &p = m.positions[m.edges[e][0]], &q = m.positions[m.edges[e][1]];
    cut_length += std::hypot(p[0] - q[0], p[1] - q[1]);
    xs.insert(p[0]), xs.insert(q[0]);
  }
  CHECK(cut_length == Approx(H));  // six unit edges
  CHECK(xs.size() == 1);           // at one x: straight across
  CHECK(std::abs(*xs.begin() - W / 2.0) <= W / 6.0);  // near the middle
  CHECK(a.size() >= 2 * H * (W / 3));
  CHECK(b.size() >= 2 * H * (W / 3));
}
