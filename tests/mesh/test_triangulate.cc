// triangulate_polygon (mesh/triangulate.h) on L-, U- and star-shaped
// polygons, collinear corners, a non-planar quad, and through build_mesh:
// the triangles turn the polygon's way (no fold) and their areas add up to
// the polygon's, so they cover it without overlap.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/triangulate.h"

using seamgen::Vec3;

namespace {

std::vector<Vec3> flat(const std::vector<std::array<double, 2>>& xy) {
  std::vector<Vec3> p;
  for (const auto& c : xy) p.push_back({c[0], c[1], 0.0});
  return p;
}

double signed_area(const std::vector<Vec3>& p) {  // in the z = 0 plane
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3& u = p[i];
    const Vec3& v = p[(i + 1) % p.size()];
    a += u[0] * v[1] - v[0] * u[1];
  }
  return 0.5 * a;
}

double tri_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

// n - 2 triangles, each with a positive area in the polygon's winding, adding
// up to the polygon's area: a cover without overlap or fold.
void check_cover(const std::vector<Vec3>& p) {
  const auto t = seamgen::triangulate_polygon(p);
  REQUIRE(t.size() == p.size() - 2);
  const double want = signed_area(p);
  const double sign = want > 0 ? 1 : -1;
  double sum = 0;
  for (const auto& k : t) {
    for (uint32_t i : k) REQUIRE(i < p.size());
    const double a = sign * tri_area(p[k[0]], p[k[1]], p[k[2]]);
    CHECK(a >= -1e-12);
    sum += a;
  }
  CHECK(sum == Approx(std::abs(want)).epsilon(1e-9));
}

}  // namespace

TEST_CASE("triangulate_polygon: concave polygons are covered without overlap", "[core][triangulate]") {
  SECTION("L") { check_cover(flat({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}})); }
  SECTION("U") { check_cover(flat({{0, 0}, {3, 0}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {1, 2}, {0, 2}})); }
  SECTION("U, starting at a reflex corner") {
    check_cover(flat({{2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 0}, {3, 0}, {3, 2}, {2, 2}}));
  }
  SECTION("five-pointed star") {
    std::vector<std::array<double, 2>> s;
    for (int i = 0; i < 10; ++i) {
      const double r = i % 2 ? 0.4 : 1.0, a = M_PI / 2 + i * M_PI / 5;
      s.push_back({r * std::cos(a), r * std::sin(a)});
    }
    check_cover(flat(s));
  }
  SECTION("clockwise L") { check_cover(flat({{0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}, {0, 0}})); }
  SECTION("comb of 20 teeth") {
    std::vector<std::array<double, 2>> s = {{0, 0}, {40, 0}};
    for (int i = 19; i >= 0; --i) {
      s.push_back({2.0 * i + 2, 3});
      s.push_back({2.0 * i + 1, 3});
      s.push_back({2.0 * i + 1, 1});
      s.push_back({2.0 * i + 0.0, 1});
    }
    check_cover(flat(s));
  }
}

TEST_CASE("triangulate_polygon: collinear corners, convex fans, non-planar quads", "[core][triangulate]") {
  // Collinear corners on two edges: no triangle may be cut at a flat corner
  // with zero area while the polygon has area elsewhere.
  const auto p = flat({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {0, 2}});
  check_cover(p);
  for (const auto& t : seamgen::triangulate_polygon(p)) CHECK(std::abs(tri_area(p[t[0]], p[t[1]], p[t[2]])) > 1e-9);
  // A strictly convex polygon keeps the fan from its first corner.
  const auto hex = seamgen::triangulate_polygon(flat({{1, 0}, {2, 0}, {3, 1}, {2, 2}, {1, 2}, {0, 1}}));
  REQUIRE(hex.size() == 4);
  for (uint32_t i = 0; i < 4; ++i) CHECK(hex[i] == std::array<uint32_t, 3>{0, i + 1, i + 2});
  // A non-planar quad: two triangles that use all four corners.
  const auto q = seamgen::triangulate_polygon({{0, 0, 0}, {1, 0, 0.3}, {1, 1, 0}, {0, 1, 0.3}});
  REQUIRE(q.size() == 2);
  // A concave quad in a tilted plane (a dart): its triangles avoid the reflex diagonal.
  const double s = std::sqrt(0.5);
  auto tilt = [&](double x, double y) { return Vec3{x, y * s, y * s}; };
  const std::vector<Vec3> dart = {tilt(0, 0), tilt(2, 1), tilt(0, 2), tilt(0.5, 1)};
  const auto d = seamgen::triangulate_polygon(dart);
  REQUIRE(d.size() == 2);
  for (const auto& t : d) {  // the diagonal 0-2 would fold: both triangles must use corner 3 and 1
    CHECK(std::find(t.begin(), t.end(), 3u) != t.end());
    CHECK(std::find(t.begin(), t.end(), 1u) != t.end());
  }
}

TEST_CASE("build_mesh triangulates a concave polygon without folds", "[core][triangulate]") {
  seamgen::InputMesh in;
  in.positions = {{0, 0, 0}, {3, 0, 0}, {3, 2, 0}, {2, 2, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  in.add_face({0, 1, 2, 3, 4, 5, 6, 7});
  seamgen::RepairReport rep;
  const seamgen::Mesh m = seamgen::build_mesh(in, {}, &rep);
  CHECK(rep.polygons_triangulated == 1);
  REQUIRE(m.num_tris() == 6);
  double area = 0;
  for (int t = 0; t < static_cast<int>(m.num_tris()); ++t) {
    const auto& f = m.tris[t];
    const auto& a = m.positions[f[0]];
    const auto& b = m.positions[f[1]];
    const auto& c = m.positions[f[2]];
    const double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    CHECK(z > 0);  // every triangle faces the polygon's way: none folded over
    area += 0.5 * z;
  }
  CHECK(area == Approx(5.0));  // the U: 3 x 2 minus its 1 x 1 notch
}
