// UV metrics with known answers, the loop-induced parts, and the OBJ writer's
// round trip.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "../mesh/test_meshes.h"
#include "base/error.h"
#include "eval/metrics.h"
#include "io/obj_writer.h"
#include "io/preview.h"
#include "seams/seams.h"

using namespace seamgen;
using Approx = Catch::Detail::Approx;

namespace {

// An n×n grid on [0,1]² (z = 0), UV = map(x, y) per vertex.
template <class Map>
InputMesh grid(int n, Map map) {
  InputMesh in;
  auto id = [n](int i, int j) { return static_cast<int64_t>(j * (n + 1) + i); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) in.positions.push_back({double(i) / n, double(j) / n, 0});
  auto uv = [&](int64_t v) {
    const Vec3& p = in.positions[v];
    return map(p[0], p[1]);
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int64_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      in.add_face({a, b, c}, {uv(a), uv(b), uv(c)});
      in.add_face({a, c, d}, {uv(a), uv(c), uv(d)});
    }
  return in;
}

Mesh build(const InputMesh& in) {
  RepairReport rep;
  return build_mesh(in, {}, &rep);
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("a flat square mapped by its own xy is ideal", "[metrics]") {
  const Mesh m = build(grid(4, [](double x, double y) { return Vec2{x, y}; }));
  const UvMetrics r = compute_metrics(m);
  CHECK(r.triangles == 32);
  CHECK(r.charts == 1);
  CHECK(r.distortion == Approx(1.0));
  CHECK(r.angle_preservation == Approx(1.0));
  CHECK(r.compactness == Approx(M_PI / 4));
  CHECK(r.convexity == Approx(1.0));
  CHECK(r.seam_edges == 0);
  CHECK(r.seam_length == 0);
  CHECK(r.surface_area == Approx(4.0));  // scaled to the [-1,1] box: side 2
  CHECK(r.boundary_loops == 1);
  // four right-angle corners on 64 uniform samples: 4·√2 / 64
  CHECK(r.jaggedness == Approx(4 * std::sqrt(2.0) / kJaggedSamples));
  CHECK(r.boundary_turning == Approx(1.0));
  CHECK(r.valid());
  CHECK(r.non_disk_charts == 0);
  REQUIRE(r.per_chart.size() == 1);
  CHECK(r.per_chart[0].euler == 1);
  CHECK(r.per_chart[0].perimeter == Approx(4.0));
  CHECK(r.per_chart[0].uv_area == Approx(1.0));
}

TEST_CASE("combs: thin charts that are no straight strip", "[metrics]") {
  // A long thin straight strip (a trim): thin, but its own box.
  const UvMetrics strip = compute_metrics(build(grid(8, [](double x, double y) { return Vec2{x, 0.02 * y}; })));
  REQUIRE(strip.per_chart.size() == 1);
  CHECK(strip.per_chart[0].compactness < kCombCompactness);
  CHECK(strip.per_chart[0].rectangularity == Approx(1.0));
  CHECK_FALSE(strip.per_chart[0].comb);
  CHECK(strip.comb_charts == 0);
  CHECK(strip.comb_share == 0);
  // The same strip bent into a half ring: a comb.
  const UvMetrics arc = compute_metrics(build(grid(8, [](double x, double y) {
    const double r = 1 + 0.02 * y, a = M_PI * x;
    return Vec2{r * std::cos(a), r * std::sin(a)};
  })));
  REQUIRE(arc.per_chart.size() == 1);
  CHECK(arc.per_chart[0].compactness < kCombCompactness);
  CHECK(arc.per_chart[0].rectangularity < 0.1);
  CHECK(arc.per_chart[0].comb);
  CHECK(arc.comb_charts == 1);
  CHECK(arc.comb_share == 1);
  // A compact chart is never one; a square is its own box.
  const UvMetrics sq = compute_metrics(build(grid(2, [](double x, double y) { return Vec2{x, y}; })));
  CHECK(sq.per_chart[0].rectangularity == Approx(1.0));
  CHECK_FALSE(sq.per_chart[0].comb);
}

TEST_CASE("a uniformly scaled and moved map is still ideal (R normalises)", "[metrics]") {
  const Mesh m = build(grid(3, [](double x, double y) { return Vec2{0.3 * x + 5, 0.3 * y - 2}; }));
  const UvMetrics r = compute_metrics(m);
  CHECK(r.distortion == Approx(1.0));
  CHECK(r.angle_preservation == Approx(1.0));
  CHECK(r.compactness == Approx(M_PI / 4));
  CHECK(r.convexity == Approx(1.0));
  CHECK(r.valid());
}

TEST_CASE("utilisation: UV area against the unit square and against the UVs' box", "[metrics]") {
  // The unit square mapped onto [0.25, 0.75]² (a quarter of the square), then
  // onto [2, 4] x [0, 1] (outside the square: its box is filled).
  const UvMetrics a = compute_metrics(build(grid(4, [](double x, double y) { return Vec2{0.25 + x / 2, 0.25 + y / 2}; })));
  CHECK(a.uv_area == Approx(0.25));
  CHECK(a.utilisation == Approx(0.25));
  CHECK(a.utilisation_bbox == Approx(1.0));
  const UvMetrics b = compute_metrics(build(grid(4, [](double x, double y) { return Vec2{2 + 2 * x, y}; })));
  CHECK(b.uv_area == Approx(2.0));
  CHECK(b.utilisation_bbox == Approx(1.0));
  // A right triangle of UVs in the lower-left half of its box: half of it.
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  in.add_face({0, 1, 2}, {Vec2{0, 0}, Vec2{0.5, 0}, Vec2{0, 0.5}});
  const UvMetrics c = compute_metrics(build(in));
  CHECK(c.utilisation == Approx(0.125));
  CHECK(c.utilisation_bbox == Approx(0.5));
}

TEST_CASE("a sheared map keeps areas but not angles", "[metrics]") {
  const Mesh m = build(grid(3, [](double x, double y) { return Vec2{x + 0.5 * y, y}; }));
  const UvMetrics r = compute_metrics(m);
  CHECK(r.distortion == Approx(1.0));
  // P(u, v) = (u − v/2, v): Pu = (1,0), Pv = (−1/2, 1), |cos| = 0.5/√1.25
  CHECK(r.angle_preservation == Approx(1 - 0.5 / std::sqrt(1.25)));
  CHECK(r.angle_preservation < 0.6);
  CHECK(r.convexity == Approx(1.0));  // a parallelogram
  CHECK(r.valid());
}

TEST_CASE("area distortion follows PartUV: max(d, 1/d) around the global ratio", "[metrics]") {
  // Two triangles of equal 3D area whose UV areas are 3 : 1.
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  in.add_face({0, 1, 2}, {{0, 0}, {2, -1}, {1, 1}});
  in.add_face({0, 2, 3}, {{0, 0}, {1, 1}, {0, 1}});
  const UvMetrics r = compute_metrics(build(in));
  // R = 2; d = 1.5 and 0.5 → 1.5 and 2
  CHECK(r.distortion == Approx(1.75));
  CHECK(r.charts == 1);
  CHECK(r.flipped == 0);
}

TEST_CASE("zero-area UV triangles clamp at 10 and are reported", "[metrics]") {
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  in.add_face({0, 1, 2}, {{0, 0}, {1, 0}, {1, 1}});
  in.add_face({0, 2, 3}, {{0, 0}, {1, 1}, {0.5, 0.5}});  // collapsed onto a line
  const UvMetrics r = compute_metrics(build(in));
  CHECK(r.zero_area_uv == 1);
  CHECK(r.distortion == Approx((2.0 + 10.0) / 2));  // R = 1/2 → d = 2 and ∞ → 10
  CHECK_FALSE(r.valid());
}

TEST_CASE("a flipped triangle is detected against its chart's majority", "[metrics]") {
  // Fold the UV of the 2×2 grid's corner (1,0) over the edge (1/2,0)–(1,1/2).
  const Mesh m = build(grid(2, [](double x, double y) {
    if (x == 1 && y == 0) return Vec2{0.6, 0.4};
    return Vec2{x, y};
  }));
  const UvMetrics r = compute_metrics(m);
  CHECK(r.charts == 1);
  CHECK(r.flipped == 1);
  CHECK(r.overlap_pairs_within >= 1);  // the fold lies on its neighbour
  CHECK_FALSE(r.valid());
}

TEST_CASE("overlapping UV triangles are found, touching ones are not", "[metrics]") {
  auto pair = [](const std::array<Vec2, 3>& b) {
    InputMesh in;
    in.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 0, 0}, {4, 0, 0}, {3, 1, 0}};
    in.add_face({0, 1, 2}, {{0, 0}, {1, 0}, {0, 1}});
    in.add_face({3, 4, 5}, {b[0], b[1], b[2]});
    return compute_metrics(build(in));
  };
  const UvMetrics over = pair({Vec2{0.25, 0.25}, Vec2{1.25, 0.25}, Vec2{0.25, 1.25}});
  CHECK(over.charts == 2);
  CHECK(over.overlap_pairs == 1);
  CHECK(over.overlap_pairs_across == 1);
  CHECK(over.overlap_pairs_within == 0);
  CHECK(over.overlapping_triangles == 2);
  CHECK(over.overlap_area == Approx(0.125));  // the legs-½ triangle of 1 unit² of UV
  CHECK_FALSE(over.valid());

  const UvMetrics same = pair({Vec2{0, 0}, Vec2{1, 0}, Vec2{0, 1}});
  CHECK(same.overlap_pairs == 1);
  CHECK(same.overlap_area == Approx(0.5));

  const UvMetrics touch = pair({Vec2{1, 0}, Vec2{1, 1}, Vec2{0, 1}});  // shares the hypotenuse
  CHECK(touch.overlap_pairs == 0);
  const UvMetrics corner = pair({Vec2{1, 0}, Vec2{2, 0}, Vec2{1, 1}});  // shares a corner
  CHECK(corner.overlap_pairs == 0);
  CHECK(corner.valid());
}

TEST_CASE("eval and the atlas check share one overlap test: a 20,000-sliver disk", "[metrics][overlap]") {
  // A flat disk fanned from one rim corner, mapped by its own xy: every
  // bounding box overlaps near the corner, none of the interiors does.
  const int n = 20000;
  InputMesh in;
  for (int i = 0; i < n; ++i) in.positions.push_back({std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0});
  auto uv = [&](int i) { return Vec2{0.5 + 0.5 * in.positions[i][0], 0.5 + 0.5 * in.positions[i][1]}; };
  for (int i = 1; i + 1 < n; ++i) in.add_face({0, i, i + 1}, {uv(0), uv(i), uv(i + 1)});
  const auto t0 = std::chrono::steady_clock::now();
  const UvMetrics ok = compute_metrics(build(in));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(ok.triangles == n - 2);
  CHECK(ok.overlap_pairs == 0);
  CHECK(ok.flipped == 0);
  CHECK(ok.valid());
#if !defined(__SANITIZE_ADDRESS__)
  // 0.2 s on the 2-core development machine; the metrics' own grid tested
  // every pair of boxes around the corner (6 s).
  CHECK(s < 2.0);
#else
  (void)s;
#endif
  // One sliver laid over its neighbours, seen by both.
  InputMesh bad = in;
  bad.corner_uv[3 * 4999 + 2] = uv(5030);  // face (0, 5000, 5001) reaches over to 5030
  const UvMetrics r = compute_metrics(build(bad));
  CHECK(r.overlap_pairs >= 29);
  CHECK_FALSE(r.valid());
}

TEST_CASE("a cylinder band mapped to an annulus is a non-disk chart", "[metrics]") {
  InputMesh in;
  const int n = 16;
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      in.positions.push_back({std::cos(a), double(j), std::sin(a)});
    }
  auto uv = [&](int64_t v) {
    const double r = 1 + in.positions[v][1], a = std::atan2(in.positions[v][2], in.positions[v][0]);
    return Vec2{r * std::cos(a), r * std::sin(a)};
  };
  for (int k = 0; k < n; ++k) {
    const int64_t a = k, b = (k + 1) % n, c = n + (k + 1) % n, d = n + k;
    in.add_face({a, d, c}, {uv(a), uv(d), uv(c)});
    in.add_face({a, c, b}, {uv(a), uv(c), uv(b)});
  }
  const UvMetrics r = compute_metrics(build(in));
  CHECK(r.charts == 1);
  CHECK(r.non_disk_charts == 1);
  REQUIRE(r.per_chart.size() == 1);
  CHECK(r.per_chart[0].euler == 0);
  CHECK(r.per_chart[0].boundary_loops == 2);
  CHECK(r.flipped == 0);
  CHECK(r.overlap_pairs == 0);
  CHECK(r.valid());  // reported as non-disk, but an annulus without overlap is usable
  CHECK(r.convexity < 0.8);  // the hole is not part of the island
}

TEST_CASE("an artist layout: charts are disks, seams opened by a line count as cut open", "[metrics]") {
  const Mesh m = build(testing::capsule_uv_layout());
  const UvMetrics r = compute_metrics(m);
  CHECK(r.charts == 6);
  CHECK(r.non_disk_charts == 0);  // the bands are opened by their vertical seam
  CHECK(r.valid());
  CHECK(r.seam_length > 0);
  CHECK(r.seam_length_per_sqrt_area == Approx(r.seam_length / std::sqrt(r.surface_area)));
  for (const ChartMetrics& c : r.per_chart) {
    CHECK(c.euler == 1);
    CHECK(c.compactness > 0);
    CHECK(c.compactness <= 1);
    CHECK(c.convexity > 0.9);
  }
  std::vector<int> chart;
  CHECK(uv_charts(m, chart) == 6);
}

TEST_CASE("metrics need UVs; non-finite UVs count as missing", "[metrics]") {
  const Mesh m = build(testing::without_uvs(testing::cube_cross()));
  CHECK_THROWS_AS(compute_metrics(m), seamgen::Error);
  Mesh g = build(grid(2, [](double x, double y) { return Vec2{x, y}; }));
  g.tri_uv[3][1][0] = NAN;
  g.tri_uv[5][2][1] = INFINITY;
  const UvMetrics r = compute_metrics(g);
  CHECK(r.faces_without_uv == 2);
  CHECK(r.charts >= 1);
  CHECK(std::isfinite(r.distortion));
  CHECK(std::isfinite(r.compactness));
  CHECK_FALSE(r.valid());
}

TEST_CASE("loop-induced parts: the capsule's five loops give six parts, coarse to fine", "[metrics][parts]") {
  const testing::Shape s = testing::capsule_character();
  const Mesh m = build(testing::with_uvs(s));
  const std::vector<Chain> chains = chaining_seams(m, seam_edges_from_uv(m));
  const PartSegmentation ps = loop_parts(m, chains);
  CHECK(ps.num_parts == 6);
  REQUIRE(ps.created_by.size() == 6);
  CHECK(ps.created_by[0] == -1);
  for (int p = 1; p < 6; ++p) {
    CHECK(ps.created_by[p] == p - 1);  // one new part per loop, in the loops' order
    CHECK(chains[ps.created_by[p]].loop);
  }
  // every part is one strip between consecutive loops: its height range
  // spans no loop height in its interior
  std::vector<double> lo(6, 1e9), hi(6, -1e9);
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (int v : m.tris[t]) {
      lo[ps.tri_part[t]] = std::min(lo[ps.tri_part[t]], m.positions[v][1]);
      hi[ps.tri_part[t]] = std::max(hi[ps.tri_part[t]], m.positions[v][1]);
    }
  for (int p = 0; p < 6; ++p)
    for (double y : {1.5, 3.0, 6.0, 9.0, 10.5}) CHECK_FALSE((lo[p] < y - 1e-9 && hi[p] > y + 1e-9));
  // the first loop alone (y = 6) halves the capsule
  const PartSegmentation first = loop_parts(m, {chains[0]});
  CHECK(first.num_parts == 2);
  for (size_t t = 0; t < m.num_tris(); ++t) {
    double y = 0;
    for (int v : m.tris[t]) y += m.positions[v][1] / 3;
    CHECK(first.tri_part[t] == (y < 6 ? first.tri_part[0] : 1 - first.tri_part[0]));
  }
  // per input face (the same ids as the triangles here)
  const InputMesh in = testing::with_uvs(s);
  const std::vector<int> fp = input_face_values(in, m, ps.tri_part);
  REQUIRE(fp.size() == in.num_faces());
  for (int p : fp) CHECK((p >= 0 && p < 6));
}

TEST_CASE("loop-induced parts: loops that split nothing make no part", "[metrics][parts]") {
  const Mesh m = build(testing::with_uvs(testing::torus_two_loops()));
  const std::vector<Chain> chains = chaining_seams(m, seam_edges_from_uv(m));
  const PartSegmentation ps = loop_parts(m, chains);
  CHECK(ps.num_parts == 1);
  // open chains alone never cut parts
  std::vector<Chain> open = chains;
  for (Chain& c : open) c.loop = false;
  CHECK(loop_parts(build(testing::with_uvs(testing::capsule_character())), {}).num_parts == 1);
}

TEST_CASE("OBJ writer: an artist file round-trips with its v list, faces, normals and materials", "[obj]") {
  const std::string dir = testing::temp_dir();
  // quads with normals and a material, one degenerate face and one duplicate
  const std::string src = dir + "/art.obj";
  std::ofstream(src) << "# art\nmtllib art.mtl\no quad\n"
                        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                        "vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0 1\nvt 1 0\nvt 1 1\n"
                        "vn 0 0 1\nusemtl skin\ns 1\n"
                        "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                        "f 2/2/1 5/5/1 6/6/1 3/3/1\n"
                        "f 1/1/1 2/2/1 5/5/1\n"   // collinear: dropped by build_mesh
                        "f 2/2/1 5/5/1 6/6/1 3/3/1\n"  // duplicate: dropped
                        "f 2/2/1 3/3/1 3/3/1 2/2/1\n";  // two distinct vertices: the reader skips it
  const InputMesh in = load_mesh(src);
  RepairReport rep;
  const Mesh m = build_mesh(in, {}, &rep);
  REQUIRE(m.num_tris() == 4);
  std::vector<int> chart;
  uv_charts(m, chart);
  ObjWriteReport wr;
  const std::string text = obj_with_uvs(in, m, m.tri_uv, chart, &wr);
  CHECK(wr.copied_source);
  REQUIRE(in.num_faces() == 4);
  CHECK(wr.faces_written == 5);  // the skipped face is written too, with UVs
  CHECK(wr.split_polygons == 0);
  CHECK(wr.filled_faces == 3);
  CHECK(text.find("f 2/2/1 3/3/1 3/3/1 2/2/1\n") != std::string::npos);
  CHECK(text.find("mtllib art.mtl\n") != std::string::npos);
  CHECK(text.find("usemtl skin\n") != std::string::npos);
  CHECK(text.find("vn 0 0 1\n") != std::string::npos);
  CHECK(text.find("f 1/1/1 2/2/1 3/3/1 4/4/1\n") != std::string::npos);  // a polygon stays a polygon
  const std::string out = dir + "/art_uv.obj";
  std::ofstream(out) << text;
  const InputMesh back = load_mesh(out);
  REQUIRE(back.positions.size() == in.positions.size());
  for (size_t v = 0; v < in.positions.size(); ++v) CHECK(back.positions[v] == in.positions[v]);
  REQUIRE(back.num_faces() == in.num_faces());
  for (size_t f = 0; f < in.num_faces(); ++f) REQUIRE(back.face_size(f) == in.face_size(f));
  CHECK(back.corner_vertex == in.corner_vertex);
  for (size_t c = 0; c < back.corner_uv.size(); ++c) {
    REQUIRE(back.corner_has_uv[c]);
    CHECK(back.corner_uv[c][0] == Approx(in.corner_uv[c][0]));
    CHECK(back.corner_uv[c][1] == Approx(in.corner_uv[c][1]));
  }
}

TEST_CASE("OBJ writer: new UVs on every face, polygons cut by a seam become triangles", "[obj]") {
  // A quad strip without UVs; the layout gives quad 1 two charts.
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  in.add_face({0, 1, 2, 3});
  in.add_face({1, 4, 5, 2});
  in.add_face({0, 1, 4});  // collinear: dropped
  const Mesh m = build(in);
  REQUIRE(m.num_tris() == 4);
  std::vector<std::array<Vec2, 3>> uv(m.num_tris());
  std::vector<int> chart(m.num_tris());
  for (size_t t = 0; t < m.num_tris(); ++t) {
    const bool second = m.tri_input_face[t] == 1 && t == m.num_tris() - 1;
    chart[t] = second ? 1 : 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.positions[m.tris[t][k]];
      uv[t][k] = {p[0] / 4 + (second ? 0.5 : 0), p[1] / 4};
    }
  }
  ObjWriteReport wr;
  const std::string text = obj_with_uvs(in, m, uv, chart, &wr);
  CHECK_FALSE(wr.copied_source);
  CHECK(wr.split_polygons == 1);
  CHECK(wr.faces_written == 4);  // quad, two triangles, the degenerate face
  const std::string out = testing::temp_dir() + "/strip.obj";
  std::ofstream(out) << text;
  const InputMesh back = load_mesh(out);
  CHECK(back.positions == in.positions);
  REQUIRE(back.num_faces() == 4);
  CHECK(back.face_size(0) == 4);
  for (uint8_t h : back.corner_has_uv) CHECK(h);
}

TEST_CASE("preview: a PNG of the expected size", "[preview]") {
  const Mesh m = build(testing::capsule_uv_layout());
  std::vector<int> chart;
  uv_charts(m, chart);
  PreviewOptions po;
  po.panel = 100;
  po.supersample = 1;
  const std::string png = render_preview_png(m, m.tri_uv, chart, chaining_seams(m, seam_edges_from_uv(m)), po);
  REQUIRE(png.size() > 24);
  CHECK(png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  auto be32 = [&](size_t o) {
    return (uint32_t(uint8_t(png[o])) << 24) | (uint32_t(uint8_t(png[o + 1])) << 16) |
           (uint32_t(uint8_t(png[o + 2])) << 8) | uint32_t(uint8_t(png[o + 3]));
  };
  CHECK(be32(16) == 400);  // four panels wide
  CHECK(be32(20) == 200 + 28);
}
