// Divide-and-conquer decoding of parts far above the training size
// (generate.h: divide_part, merge_patch_seams, generate_seams with
// max_patch_tris): known answers on grids, spheres and capsules made here,
// and the whole cut pipeline on a 50k-triangle capsule.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <set>
#include <vector>

#include "atlas/atlas.h"
#include "base/error.h"
#include "model/generate.h"
#include "mesh/mesh.h"
#include "model/model.h"
#include "seams/seams.h"

namespace {

using seamgen::Mesh;

constexpr double kPi = 3.14159265358979323846;

// n x n quads in the unit square, two triangles each.
Mesh grid(int n) {
  seamgen::InputMesh in;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) in.positions.push_back({double(i) / n, double(j) / n, 0});
  auto id = [&](int i, int j) { return int64_t(j) * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      in.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      in.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return seamgen::build_mesh(in, {}, nullptr);
}

// A surface of revolution around z through the profile (z, radius), closed
// by a pole at each end: `seg` segments around.
Mesh revolve(const std::vector<std::pair<double, double>>& profile, double z_top, double z_bottom, int seg) {
  seamgen::InputMesh in;
  in.positions.push_back({0, 0, z_top});
  for (const auto& [z, r] : profile)
    for (int k = 0; k < seg; ++k) {
      const double ph = 2 * kPi * k / seg;
      in.positions.push_back({r * std::cos(ph), r * std::sin(ph), z});
    }
  in.positions.push_back({0, 0, z_bottom});
  const int rings = static_cast<int>(profile.size());
  auto id = [&](int r, int k) { return int64_t(1 + r * seg + (k % seg)); };
  const int64_t south = 1 + int64_t(rings) * seg;
  for (int k = 0; k < seg; ++k) in.add_face({0, id(0, k), id(0, k + 1)});
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < seg; ++k) {
      in.add_face({id(r, k), id(r + 1, k), id(r + 1, k + 1)});
      in.add_face({id(r, k), id(r + 1, k + 1), id(r, k + 1)});
    }
  for (int k = 0; k < seg; ++k) in.add_face({south, id(rings - 1, k + 1), id(rings - 1, k)});
  return seamgen::build_mesh(in, {}, nullptr);
}

Mesh sphere(int seg, int rings) {
  std::vector<std::pair<double, double>> p;
  for (int r = 1; r < rings; ++r) p.push_back({std::cos(kPi * r / rings), std::sin(kPi * r / rings)});
  return revolve(p, 1, -1, seg);
}

// Capsule of radius 0.5 along z, cylinder length `len`; cap_rings rings per
// hemisphere, cyl_rings ring steps along the cylinder.
Mesh capsule(int seg, int cap_rings, int cyl_rings, double len) {
  std::vector<std::pair<double, double>> p;
  const double r = 0.5;
  for (int i = 1; i <= cap_rings; ++i) {
    const double th = (kPi / 2) * i / cap_rings;
    p.push_back({len / 2 + r * std::cos(th), r * std::sin(th)});
  }
  for (int i = 1; i < cyl_rings; ++i) p.push_back({len / 2 - len * i / cyl_rings, r});
  for (int i = cap_rings; i >= 1; --i) {
    const double th = (kPi / 2) * i / cap_rings;
    p.push_back({-len / 2 - r * std::cos(th), r * std::sin(th)});
  }
  return revolve(p, len / 2 + r, -len / 2 - r, seg);
}

std::vector<int> patch_sizes(const std::vector<int>& patch, int n) {
  std::vector<int> s(n, 0);
  for (int p : patch) ++s.at(p);
  return s;
}

// Every patch is edge-connected.
bool patches_connected(const Mesh& m, const std::vector<int>& patch, int n) {
  std::vector<int> comp(m.num_tris(), -1);
  int pieces = 0;
  for (size_t s = 0; s < m.num_tris(); ++s) {
    if (comp[s] >= 0) continue;
    std::vector<int> st{static_cast<int>(s)};
    comp[s] = pieces;
    while (!st.empty()) {
      const int t = st.back();
      st.pop_back();
      for (int k = 0; k < 3; ++k) {
        const auto& et = m.edge_tris[m.tri_edges[t][k]];
        const int g = et[0] == t ? et[1] : et[0];
        if (g >= 0 && comp[g] < 0 && patch[g] == patch[t]) {
          comp[g] = pieces;
          st.push_back(g);
        }
      }
    }
    ++pieces;
  }
  return pieces == n;
}

std::vector<int> interior_boundary_edges(const Mesh& m, const std::vector<int>& patch) {
  std::vector<int> out;
  for (size_t e = 0; e < m.edges.size(); ++e) {
    const auto& et = m.edge_tris[e];
    if (et[1] >= 0 && patch[et[0]] != patch[et[1]]) out.push_back(static_cast<int>(e));
  }
  return out;
}

// Charts that needed no cut to become disks: build_atlas added none.
seamgen::AtlasReport atlas_of(const Mesh& m, const std::vector<int>& seams, seamgen::Atlas* out = nullptr) {
  seamgen::AtlasReport rep;
  seamgen::AtlasOptions o;
  seamgen::Atlas a = seamgen::build_atlas(m, seams, o, &rep);
  const seamgen::AtlasCheck c = seamgen::check_atlas(m, a);
  CHECK(c.valid());
  INFO(c.first_problem);
  if (out) *out = std::move(a);
  return rep;
}

}  // namespace

TEST_CASE("divide_part: a part within the limit is one patch", "[divide]") {
  const Mesh m = grid(10);  // 200 triangles
  int n = -1;
  const auto p = seamgen::divide_part(m, 200, &n);
  CHECK(n == 1);
  CHECK(p == std::vector<int>(200, 0));
  CHECK(seamgen::divide_part(m, 0, &n) == std::vector<int>(200, 0));
  CHECK(n == 1);
}

TEST_CASE("divide_part: a grid is cut into connected patches within the limit", "[divide]") {
  const Mesh m = grid(100);  // 20000 triangles
  int n = 0;
  const auto p = seamgen::divide_part(m, 2000, &n);
  REQUIRE(p.size() == m.num_tris());
  const auto sizes = patch_sizes(p, n);
  CHECK(*std::max_element(sizes.begin(), sizes.end()) <= 2000);
  // Balanced cuts (30..70%): at least 10 patches, and none a sliver.
  CHECK(n >= 10);
  CHECK(n <= 40);
  CHECK(*std::min_element(sizes.begin(), sizes.end()) >= 300);
  CHECK(patches_connected(m, p, n));
  int n2 = 0;
  CHECK(seamgen::divide_part(m, 2000, &n2) == p);  // deterministic
}

TEST_CASE("divide_part: a long capsule is cut across its axis, along one ring", "[divide]") {
  const int seg = 32;
  const Mesh m = capsule(seg, 8, 40, 6.0);
  const int F = static_cast<int>(m.num_tris());
  int n = 0;
  const auto p = seamgen::divide_part(m, (3 * F) / 4, &n);  // one cut is enough
  REQUIRE(n == 2);
  // The cheapest cut is a ring of the cylinder: `seg` edges at one height.
  const auto b = interior_boundary_edges(m, p);
  CHECK(b.size() == static_cast<size_t>(seg));
  std::set<double> z;
  for (int e : b)
    for (int v : m.edges[e]) z.insert(std::round(m.positions[v][2] * 1e9) / 1e9);
  CHECK(z.size() == 1);
  // A closed capsule cut along a ring gives two disks; no patch boundary is
  // needed for topology, so with no curvature limit both are joined again.
  CHECK(seamgen::merge_patch_seams(m, p, {}, 1e9).empty());
}

TEST_CASE("merge_patch_seams: known answers", "[divide]") {
  SECTION("a flat grid needs none of its patch boundaries") {
    const Mesh m = grid(60);
    int n = 0;
    const auto p = seamgen::divide_part(m, 1000, &n);
    REQUIRE(n > 4);
    CHECK_FALSE(interior_boundary_edges(m, p).empty());
    CHECK(seamgen::merge_patch_seams(m, p, {}, kPi).empty());
    CHECK(seamgen::merge_patch_seams(m, p, {}, 0.0).empty());  // flat: curvature 0
  }
  SECTION("negative max_curvature keeps every patch boundary") {
    const Mesh m = grid(60);
    int n = 0;
    const auto p = seamgen::divide_part(m, 1000, &n);
    CHECK(seamgen::merge_patch_seams(m, p, {}, -1.0) == interior_boundary_edges(m, p));
  }
  SECTION("model seams are always kept") {
    const Mesh m = grid(60);
    int n = 0;
    const auto p = seamgen::divide_part(m, 1000, &n);
    // A seam across the middle row of vertices (y = 0.5), x in [0.25, 0.75].
    std::vector<int> seam;
    for (size_t e = 0; e < m.edges.size(); ++e) {
      const auto& a = m.positions[m.edges[e][0]];
      const auto& b = m.positions[m.edges[e][1]];
      if (std::abs(a[1] - 0.5) < 1e-9 && std::abs(b[1] - 0.5) < 1e-9 && std::min(a[0], b[0]) >= 0.25 - 1e-9 &&
          std::max(a[0], b[0]) <= 0.75 + 1e-9)
        seam.push_back(static_cast<int>(e));
    }
    REQUIRE(seam.size() == 30);
    std::sort(seam.begin(), seam.end());
    const auto out = seamgen::merge_patch_seams(m, p, seam, kPi);
    for (int e : seam) CHECK(std::binary_search(out.begin(), out.end(), e));
    // Where the seam ends inside a patch that is joined to its neighbours, a
    // piece of patch boundary stays so that the seam still reaches a
    // boundary: every chart a disk, nothing for the atlas to add.
    const auto all = interior_boundary_edges(m, p);
    std::vector<int> extra;
    std::set_difference(out.begin(), out.end(), seam.begin(), seam.end(), std::back_inserter(extra));
    for (int e : extra) CHECK(std::binary_search(all.begin(), all.end(), e));
    CHECK(extra.size() < all.size() / 4);
    const auto rep = atlas_of(m, out);
    CHECK(rep.added_disk_edges == 0);
    CHECK(rep.added_boundary_edges == 0);
  }
  SECTION("a sphere keeps boundaries so that every chart is a disk of bounded curvature") {
    const Mesh m = sphere(64, 32);  // 4032 triangles, total curvature 4 pi
    int n = 0;
    const auto p = seamgen::divide_part(m, 500, &n);
    REQUIRE(n >= 8);
    const auto all = interior_boundary_edges(m, p);
    // Only developable joins: a sphere has none.
    CHECK(seamgen::merge_patch_seams(m, p, {}, 0.0) == all);
    const auto kept = seamgen::merge_patch_seams(m, p, {}, kPi);
    CHECK_FALSE(kept.empty());
    CHECK(kept.size() < all.size());
    for (int e : kept) CHECK(std::binary_search(all.begin(), all.end(), e));
    // Every chart is already a disk: the atlas adds no cut.
    const auto rep = atlas_of(m, kept);
    CHECK(rep.added_disk_edges == 0);
    CHECK(rep.added_boundary_edges == 0);
    CHECK(rep.charts >= 4);  // 4 pi of curvature in pieces of at most pi
  }
  SECTION("bad input") {
    const Mesh m = grid(4);
    CHECK_THROWS_AS(seamgen::merge_patch_seams(m, {0, 1}, {}, kPi), seamgen::Error);
    CHECK_THROWS_AS(seamgen::merge_patch_seams(m, std::vector<int>(m.num_tris(), 0), {100000}, kPi), seamgen::Error);
  }
}

TEST_CASE("patch seeds are derived per patch", "[divide]") {
  CHECK(seamgen::patch_seed(7, 0) == 7 + 0xD1B54A32D192ED03ULL);
  CHECK(seamgen::patch_seed(7, 2) == 7 + 3 * 0xD1B54A32D192ED03ULL);
}

TEST_CASE("generate_seams divides a part above max_patch_tris", "[divide]") {
  auto model = seamgen::Model::default_model();
  const Mesh m = capsule(48, 10, 40, 4.0);  // 48*(2*10+39)*2 = 5664 triangles
  seamgen::GenerateOptions o;
  o.seed = 3;
  o.max_patch_tris = 1000;
  o.threads = 1;
  const auto a = seamgen::generate_seams(*model, m, o);
  REQUIRE(a.parts.size() == 1);
  const auto& part = a.parts[0];
  CHECK(a.stats.divided == 1);
  REQUIRE(part.patches.size() >= 6);
  CHECK(a.stats.patches == static_cast<int>(part.patches.size()));
  int tris = 0;
  for (const auto& p : part.patches) {
    CHECK(p.n_tris <= 1000);
    CHECK(p.steps > 0);
    tris += p.n_tris;
  }
  CHECK(tris == static_cast<int>(m.num_tris()));
  CHECK(part.tokens.empty());
  CHECK(part.patch_boundary_edges > 0);
  CHECK(part.kept_boundary_edges <= part.patch_boundary_edges);
  o.threads = 2;
  const auto b = seamgen::generate_seams(*model, m, o);
  REQUIRE(b.parts.size() == 1);
  CHECK(seamgen::chain_edges(m, a.chains()) == seamgen::chain_edges(m, b.chains()));
  for (size_t p = 0; p < part.patches.size(); ++p) {
    CHECK(b.parts[0].patches[p].steps == part.patches[p].steps);
    CHECK(b.parts[0].patches[p].seed == seamgen::patch_seed(3, static_cast<int>(p)));
  }
  // max_patch_tris = 0: the part is decoded whole, as before.
  o.max_patch_tris = 0;
  const auto whole = seamgen::generate_seams(*model, m, o);
  CHECK(whole.stats.divided == 0);
  CHECK(whole.parts[0].patches.empty());
  CHECK(whole.parts[0].steps == static_cast<int>(whole.parts[0].tokens.size()));
  o.max_patch_tris = -1;
  CHECK_THROWS_AS(seamgen::generate_seams(*model, m, o), seamgen::Error);
}

TEST_CASE("a 50k-triangle capsule gets seams and a valid atlas", "[divide][large]") {
  auto model = seamgen::Model::default_model();
  const Mesh m = capsule(128, 40, 120, 3.0);  // 128*(2*40+119)*2 = 50944 triangles
  REQUIRE(m.num_tris() >= 50000);
  seamgen::GenerateOptions o;
  o.seed = 11;
  o.threads = 1;
  const auto t0 = std::chrono::steady_clock::now();
  const auto a = seamgen::generate_seams(*model, m, o);
  const double s1 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(a.parts.size() == 1);
  for (const auto& p : a.parts[0].patches) CHECK(p.n_tris <= o.max_patch_tris);
  CHECK(a.parts[0].patches.size() >= 26);  // 50944 / 2000
  o.threads = 2;
  const auto t1 = std::chrono::steady_clock::now();
  const auto b = seamgen::generate_seams(*model, m, o);
  const double s2 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const std::vector<int> seams = seamgen::chain_edges(m, a.chains());
  CHECK(seams == seamgen::chain_edges(m, b.chains()));
  const auto t2 = std::chrono::steady_clock::now();
  seamgen::Atlas atlas;
  const auto rep = atlas_of(m, seams, &atlas);
  const double sa = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  CHECK(atlas.tri_uv.size() == m.num_tris());
  CHECK(atlas.tri_chart.size() == m.num_tris());
  WARN(m.num_tris() << " triangles: " << a.parts[0].patches.size() << " patches, seams " << s1 << " s (1 thread), "
                    << s2 << " s (2 threads), atlas " << sa << " s; " << rep.charts << " charts, "
                    << a.parts[0].kept_boundary_edges << " of " << a.parts[0].patch_boundary_edges
                    << " patch-boundary edges kept, max area stretch " << rep.max_area_stretch);
}

// Timing table for bench/RESULTS.md, "Meshes far above the training size" (not run by ctest):
//   build/tests/model/test_divide "[.scale]"
TEST_CASE("scaling: capsules of 10k, 50k and 100k triangles at 1 and 2 threads", "[.scale]") {
  // the CLI's default encoder arithmetic
  auto model = seamgen::Model::default_model(seamgen::EncoderMath::kBF16);
  struct Size {
    int seg, cap, cyl;
  };
  for (const Size& z : {Size{56, 18, 54}, Size{128, 40, 120}, Size{180, 56, 170}}) {
    const Mesh m = capsule(z.seg, z.cap, z.cyl, 3.0);
    std::vector<int> ref;
    for (int threads : {1, 2}) {
      seamgen::GenerateOptions o;
      o.seed = 11;
      o.threads = threads;
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = seamgen::generate_seams(*model, m, o);
      const double sg = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::vector<int> seams = seamgen::chain_edges(m, r.chains());
      if (threads == 1) ref = seams;
      CHECK(seams == ref);
      for (const auto& p : r.parts[0].patches) CHECK(p.n_tris <= o.max_patch_tris);
      double sa = 0;
      int charts = 0;
      if (threads == 1) {
        const auto t1 = std::chrono::steady_clock::now();
        seamgen::Atlas atlas;
        charts = atlas_of(m, seams, &atlas).charts;
        sa = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      }
      WARN(m.num_tris() << " triangles, " << threads << " thread(s): " << r.parts[0].patches.size()
                        << " patches, seams " << sg << " s (divide " << r.parts[0].divide_ms / 1000 << " s, merge "
                        << r.parts[0].merge_ms / 1000 << " s, encode+decode CPU "
                        << (r.stats.encode_ms + r.stats.decode_ms) / 1000 << " s)"
                        << (threads == 1 ? ", atlas " + std::to_string(sa) + " s, " + std::to_string(charts) + " charts"
                                         : std::string()));
    }
  }
}
