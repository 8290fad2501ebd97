// Mesh core: loading, welding, repair, connectivity, sampling.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>

#include "base/error.h"
#include "mesh/mesh.h"
#include "model/rng.h"
#include "test_meshes.h"

using namespace seamgen;
using namespace seamgen::testing;

namespace {

Mesh build(const InputMesh& in, RepairReport* rep = nullptr) { return build_mesh(in, BuildOptions{}, rep); }

// Independent check: OpenMesh's own half-edge structure must accept every
// triangle of a repaired mesh.
size_t openmesh_rejected(const Mesh& m) {
  OpenMesh::TriMesh_ArrayKernelT<> om;
  std::vector<OpenMesh::VertexHandle> vh;
  for (const auto& p : m.positions) vh.push_back(om.add_vertex({float(p[0]), float(p[1]), float(p[2])}));
  size_t rejected = 0;
  for (const auto& t : m.tris)
    if (!om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid()) ++rejected;
  return rejected;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace

TEST_CASE("PCG32 matches the reference generator", "[rng]") {
  // pcg32_srandom_r(&rng, 42, 54) from the PCG reference implementation.
  Pcg32 rng(42, 54);
  const uint32_t expect[6] = {0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (uint32_t e : expect) CHECK(rng.next_u32() == e);
  Pcg32 a(7), b(7);
  for (int i = 0; i < 100; ++i) {
    const double x = a.next_double();
    REQUIRE(x == b.next_double());
    REQUIRE(x >= 0.0);
    REQUIRE(x < 1.0);
  }
}

TEST_CASE("a clean mesh passes through unchanged", "[mesh]") {
  const Shape s = capsule_character();
  RepairReport rep;
  const Mesh m = build(without_uvs(s), &rep);
  CHECK(m.num_vertices() == s.positions.size());
  CHECK(m.num_tris() == s.tris.size());
  CHECK(rep.flipped_faces == 0);
  CHECK_FALSE(rep.changed_topology());
  CHECK(rep.welded_vertices == 0);
  for (size_t v = 0; v < m.num_vertices(); ++v) CHECK(m.vertex_input[v] == static_cast<int>(v));
  for (size_t t = 0; t < m.num_tris(); ++t) CHECK(m.tris[t] == s.tris[t]);
  // closed surface: every edge has two triangles, Euler characteristic 2
  for (size_t e = 0; e < m.edges.size(); ++e) CHECK_FALSE(m.is_boundary_edge(static_cast<int>(e)));
  CHECK(int(m.num_vertices()) - int(m.edges.size()) + int(m.num_tris()) == 2);
  CHECK(openmesh_rejected(m) == 0);
}

TEST_CASE("an OBJ with vertices split at seams welds back", "[mesh][io]") {
  const Shape s = capsule_character();
  const InputMesh split = with_uvs(s, /*split_vertices=*/true);
  REQUIRE(split.positions.size() > s.positions.size());
  const std::string path = temp_dir() + "/capsule_split.obj";
  write_obj(path, split);
  const InputMesh in = load_mesh(path);
  CHECK(in.positions.size() == split.positions.size());
  CHECK(in.num_faces() == s.tris.size());
  CHECK(in.has_uv);
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_vertices() == s.positions.size());
  CHECK(rep.welded_vertices == split.positions.size() - s.positions.size());
  CHECK(m.num_tris() == s.tris.size());
  CHECK_FALSE(rep.changed_topology());
  // each welded vertex names its lowest input id, which has its position
  for (size_t v = 0; v < m.num_vertices(); ++v) CHECK(in.positions[m.vertex_input[v]] == m.positions[v]);
  // triangle corners link back to the input corners, input vertices forward
  for (size_t t = 0; t < m.num_tris(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = m.tri_input_corner[t][k];
      CHECK(m.input_to_vertex[in.corner_vertex[c]] == m.tris[t][k]);
      CHECK(in.corner_uv[c] == m.tri_uv[t][k]);
    }
}

TEST_CASE("per-corner UVs are read from OBJ", "[io]") {
  const std::string p = write_text("quad.obj",
                                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0.25 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                   "f 1/1 2/2 3/3 4/4\n");
  const InputMesh in = load_mesh(p);
  REQUIRE(in.num_faces() == 1);
  REQUIRE(in.face_size(0) == 4);
  CHECK(in.corner_has_uv[0]);
  CHECK(in.corner_uv[0][0] == Approx(0.25));
  CHECK(in.corner_uv[2][1] == Approx(1.0));
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_tris() == 2);
  CHECK(rep.polygons_triangulated == 1);
  CHECK(m.tri_has_uv[0]);
  CHECK(m.tri_uv[0][0][0] == Approx(0.25));
}

TEST_CASE("OBJ faces the reader cannot hand over are counted as degenerate", "[io][repair]") {
  const std::string p = write_text("collapsed.obj",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nf 1 2 2 1\nf 3 3 3\n");
  const InputMesh in = load_mesh(p);
  CHECK(in.num_faces() == 2);
  CHECK(in.reader_skipped_faces == 2);
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(rep.input_faces == 4);
  CHECK(rep.degenerate_faces == 2);
  CHECK(m.num_tris() == 2);
}

TEST_CASE("the same mesh in OBJ, PLY, OFF and STL gives the same topology mesh", "[io]") {
  const Shape s = torus_two_loops();
  const InputMesh ref = without_uvs(s);
  const std::string d = temp_dir();
  write_obj(d + "/t.obj", ref);
  write_ply(d + "/t.ply", ref);
  write_off(d + "/t.off", ref);
  write_stl(d + "/t.stl", ref);
  const Mesh a = build(load_mesh(d + "/t.obj"));
  for (const char* ext : {"ply", "off"}) {
    INFO(ext);
    const Mesh b = build(load_mesh(d + "/t." + ext));
    CHECK(b.tris == a.tris);
    REQUIRE(b.num_vertices() == a.num_vertices());
    for (size_t v = 0; v < a.num_vertices(); ++v)
      for (int k = 0; k < 3; ++k) CHECK(b.positions[v][k] == Approx(a.positions[v][k]).margin(1e-6));
  }
  // STL stores a triangle soup: same triangles by position once welded.
  const Mesh c = build(load_mesh(d + "/t.stl"));
  REQUIRE(c.num_tris() == a.num_tris());
  REQUIRE(c.num_vertices() == a.num_vertices());
  auto key = [](const Mesh& m, int t) {
    std::array<std::array<long, 3>, 3> k;
    for (int i = 0; i < 3; ++i)
      for (int d2 = 0; d2 < 3; ++d2) k[i][d2] = std::lround(m.positions[m.tris[t][i]][d2] * 1e5);
    std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
    return k;
  };
  std::vector<std::array<std::array<long, 3>, 3>> ka, kc;
  for (size_t t = 0; t < a.num_tris(); ++t) {
    ka.push_back(key(a, int(t)));
    kc.push_back(key(c, int(t)));
  }
  std::sort(ka.begin(), ka.end());
  std::sort(kc.begin(), kc.end());
  CHECK(ka == kc);
}

namespace {

template <class T>
std::string big_endian(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  return std::string(reinterpret_cast<char*>(b), sizeof(T));
}

}  // namespace

TEST_CASE("readers: big-endian PLY with doubles, STOFF texcoords, text STL with blank lines", "[io]") {
  // Binary big-endian PLY: double coordinates, a colour byte and a trailing
  // int per face are walked past; uint indices in a "vertex_index" list.
  {
    std::string d = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                    "property double z\nproperty uchar red\nelement face 1\nproperty list uchar uint vertex_index\n"
                    "property int flags\nend_header\n";
    const double xyz[3][3] = {{0.1, 0, 0}, {1, 0, 0.25}, {0, 1, 1e-9}};
    for (const auto& p : xyz) d += big_endian(p[0]) + big_endian(p[1]) + big_endian(p[2]) + std::string(1, '\x07');
    d += std::string(1, '\x03') + big_endian(uint32_t{0}) + big_endian(uint32_t{1}) + big_endian(uint32_t{2}) +
         big_endian(int32_t{-3});
    const InputMesh in = load_mesh(write_text("be.ply", d));
    REQUIRE(in.positions.size() == 3);
    REQUIRE(in.num_faces() == 1);
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) CHECK(in.positions[v][k] == xyz[v][k]);  // doubles kept exactly
    CHECK(in.corner_vertex == std::vector<int64_t>{0, 1, 2});
    CHECK_FALSE(in.has_uv);
  }
  // STOFF: s t are the last two numbers of each vertex line, per-vertex UVs.
  {
    const InputMesh in = load_mesh(write_text("st.off", "STOFF\n3 1 0\n0 0 0 0.25 0.5\n1 0 0 0.75 0.5\n0 1 0 0.25 1\n"
                                                        "3 0 1 2\n"));
    REQUIRE(in.num_faces() == 1);
    REQUIRE(in.has_uv);
    CHECK(in.corner_uv[1][0] == 0.75f);
    CHECK(in.corner_uv[2][1] == 1.0f);
  }
  // Text STL: blank lines inside a facet are skipped; equal corners are one
  // vertex; a facet whose corners are not three vertices is no face.
  {
    const InputMesh in = load_mesh(write_text(
        "blank.stl", "solid t\nfacet normal 0 0 1\n outer loop\n\n  vertex 0 0 0\n  vertex 1 0 0\n\n  vertex 0 1 0\n"
                     " endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n"
                     "  vertex 0 1 0\n endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 1 0 0\n"
                     "  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid t\n"));
    CHECK(in.positions.size() == 4);
    CHECK(in.num_faces() == 2);
    CHECK(in.corner_vertex == std::vector<int64_t>{0, 1, 2, 1, 3, 2});
  }
  // A vertex line with two coordinates is named, not read as some point.
  try {
    load_mesh(write_text("short.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n"
                                      "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n"));
    FAIL("loaded");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("line 5: a vertex needs three coordinates, this one has 2") != std::string::npos);
  }
}

TEST_CASE("degenerate, duplicate and double-sided faces are dropped and counted", "[mesh][repair]") {
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0, 0}, {0, 0, 0}, {5, 5, 5}};
  in.add_face({0, 1, 2});
  in.add_face({1, 3, 2});
  in.add_face({1, 2, 0});  // same triangle, same winding (rotated)
  in.add_face({0, 2, 1});  // back face of the first
  in.add_face({0, 1, 4});  // collinear: zero area
  in.add_face({5, 1, 2});  // vertex 5 welds onto 0: a duplicate again
  in.add_face({0, 0, 1});  // repeated vertex
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_tris() == 2);
  CHECK(rep.duplicate_faces == 2);
  CHECK(rep.double_sided_faces == 1);
  CHECK(rep.degenerate_faces == 2);
  CHECK(rep.welded_vertices == 1);
  CHECK(rep.unreferenced_vertices == 1);
  CHECK(m.num_vertices() == 4);
  CHECK(m.tri_input_face[0] == 0);
  CHECK(m.tri_input_face[1] == 1);
}

TEST_CASE("a non-manifold fan keeps every face", "[mesh][repair]") {
  // Four triangles around the edge (0,1) like pages of a book, plus a
  // bow-tie: two triangles touching the book only at vertex 6.
  InputMesh in;
  in.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5}, {0, 1, 0.5}, {-1, 0, 0.5}, {0, -1, 0.5},
                  {3, 0, 0},  {4, 1, 0}, {4, -1, 0}, {2, 1, 0},    {2, -1, 0}};
  in.add_face({0, 1, 2});
  in.add_face({1, 0, 3});
  in.add_face({0, 1, 4});
  in.add_face({1, 0, 5});
  in.add_face({6, 7, 8});
  in.add_face({6, 9, 10});
  in.add_face({2, 6, 10});  // touches the book at vertex 2 only, the bow-tie along (6,10)
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_tris() == in.num_faces());
  CHECK(rep.nonmanifold_edges == 1);
  CHECK(rep.split_vertices >= 1);
  CHECK(openmesh_rejected(m) == 0);
  // every input face survives exactly once
  std::vector<int> seen(in.num_faces(), 0);
  for (int f : m.tri_input_face) ++seen[f];
  for (int c : seen) CHECK(c == 1);
  // copies still name their input vertex
  for (size_t v = 0; v < m.num_vertices(); ++v) CHECK(in.positions[m.vertex_input[v]] == m.positions[v]);
}

TEST_CASE("inconsistent winding is re-wound, not dropped", "[mesh][repair]") {
  Shape s = cylinder_loop_cut();
  InputMesh in = without_uvs(s);
  // flip every third triangle
  for (size_t f = 0; f < in.num_faces(); f += 3) std::swap(in.corner_vertex[3 * f + 1], in.corner_vertex[3 * f + 2]);
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_tris() == s.tris.size());
  CHECK(rep.flipped_faces > 0);
  CHECK(rep.split_vertices == 0);
  CHECK(openmesh_rejected(m) == 0);
  // all outward again: the winding most of the surface had wins
  const auto vn = vertex_normals(m);
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    const auto& p = m.positions[v];
    const double radial = p[0] * vn[v][0] + p[2] * vn[v][2];
    const double axial = std::abs(vn[v][1]);
    CHECK((radial > 0 || axial > 0.5));
  }
}

TEST_CASE("a Moebius strip is cut where it cannot be oriented", "[mesh][repair]") {
  InputMesh in;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * M_PI * i / n, w = 0.3;
    for (int s : {-1, 1}) {
      const double t = s * w;
      in.positions.push_back({(1 + t * std::cos(u / 2)) * std::cos(u), (1 + t * std::cos(u / 2)) * std::sin(u),
                              t * std::sin(u / 2)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // twist
    in.add_face({a, c, d});
    in.add_face({a, d, b});
  }
  RepairReport rep;
  const Mesh m = build(in, &rep);
  CHECK(m.num_tris() == in.num_faces());
  CHECK(openmesh_rejected(m) == 0);
  CHECK(rep.changed_topology());
}

TEST_CASE("bad input gives a clear error naming the problem", "[io][errors]") {
  auto message = [](const std::string& path) -> std::string {
    try {
      const InputMesh in = load_mesh(path);
      build_mesh(in, BuildOptions{}, nullptr);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  CHECK_THAT(message(temp_dir() + "/missing.obj"), Catch::Contains("no such file"));
  CHECK_THAT(message(write_text("empty.obj", "")), Catch::Contains("empty file"));
  CHECK_THAT(message(write_text("garbage.obj", std::string("\x7f\x45\x4c\x46\x00\x01\x02garbage\xff\xfe", 16))),
             Catch::Contains("no faces"));
  CHECK_THAT(message(write_text("mesh.xyz", "1 2 3\n")), Catch::Contains("unsupported format"));
  CHECK_THAT(message(write_text("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")), Catch::Contains("no faces"));
  CHECK_THAT(message(write_text("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")),
             Catch::Contains("refers to vertex 8"));
  CHECK_THAT(message(write_text("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")),
             Catch::Contains("not a finite number"));
  CHECK_THAT(message(write_text("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n")),
             Catch::Contains("line 3"));
  CHECK_THAT(message(write_text("word.obj", "v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n")),
             Catch::Contains("not a finite number"));
  {
    InputMesh arr;  // arrays handed in directly can still hold NaN
    arr.positions = {{0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}};
    arr.add_face({0, 1, 2});
    CHECK_THROWS_WITH(build_mesh(arr, BuildOptions{}, nullptr), Catch::Contains("non-finite"));
  }
  CHECK_THAT(message(write_text("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")),
             Catch::Contains("no non-degenerate face"));
  CHECK_THAT(message(temp_dir()), Catch::Contains("directory"));
}

TEST_CASE("1-ring tables list neighbours counter-clockwise from a geometric start", "[mesh]") {
  const Mesh m = build(without_uvs(capsule_character()));
  REQUIRE(m.ring_offsets.size() == m.num_vertices() + 1);
  for (int v = 0; v < int(m.num_vertices()); ++v) {
    const int b = m.ring_offsets[v], e = m.ring_offsets[v + 1];
    REQUIRE(e - b >= 3);
    // consecutive neighbours span a triangle (v, n_i, n_i+1) in its winding
    for (int i = b; i < e; ++i) {
      const int a = m.ring[i], c = m.ring[i + 1 < e ? i + 1 : b];
      const bool found = std::any_of(m.tris.begin(), m.tris.end(), [&](const std::array<int, 3>& t) {
        for (int k = 0; k < 3; ++k)
          if (t[k] == v && t[(k + 1) % 3] == a && t[(k + 2) % 3] == c) return true;
        return false;
      });
      CHECK(found);
    }
    // closed surface: the ring starts at its smallest position
    for (int i = b + 1; i < e; ++i) CHECK_FALSE(position_less(m.positions[m.ring[i]], m.positions[m.ring[b]]));
  }
  // open fan: a boundary vertex starts at its leading boundary edge
  InputMesh fan;
  fan.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  fan.add_face({0, 1, 2});
  fan.add_face({0, 2, 3});
  const Mesh f = build(fan);
  const std::vector<int> ring0(f.ring.begin() + f.ring_offsets[0], f.ring.begin() + f.ring_offsets[1]);
  CHECK(ring0 == std::vector<int>{1, 2, 3});
}

TEST_CASE("components, extraction, area and normals", "[mesh]") {
  Shape a = cube_cross(), b = torus_two_loops();
  InputMesh in = without_uvs(a);
  const int off = int(in.positions.size());
  for (auto p : b.positions) in.positions.push_back({p[0] + 10, p[1], p[2]});
  for (const auto& t : b.tris) in.add_face({t[0] + off, t[1] + off, t[2] + off});
  const Mesh m = build(in);
  std::vector<int> comp;
  REQUIRE(connected_components(m, comp) == 2);
  CHECK(comp.front() == 0);
  CHECK(comp.back() == 1);
  std::vector<int> parent;
  const Mesh cube = extract_component(m, comp, 0, &parent);
  CHECK(cube.num_tris() == 12);
  CHECK(cube.num_vertices() == 8);
  CHECK(surface_area(cube) == Approx(6.0));
  for (size_t v = 0; v < cube.num_vertices(); ++v) CHECK(cube.positions[v] == m.positions[parent[v]]);
  const auto n = vertex_normals(cube);
  for (size_t v = 0; v < cube.num_vertices(); ++v) {
    // corners of the unit cube: normals point away from the centre
    double d = 0;
    for (int k = 0; k < 3; ++k) d += n[v][k] * (cube.positions[v][k] - 0.5);
    CHECK(d > 0);
  }
}

TEST_CASE("surface sampling is seeded and area-weighted", "[mesh][sampling]") {
  // Two unit squares, one of them scaled ×3 in area: ~1:3 of the samples.
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 0, 0}, {8, 0, 0}, {8, 1, 0}, {5, 1, 0}};
  in.add_face({0, 1, 2, 3});
  in.add_face({4, 5, 6, 7});
  const Mesh m = build(in);
  const PointSample a = sample_surface(m, 4000, 11), b = sample_surface(m, 4000, 11), c = sample_surface(m, 4000, 12);
  CHECK(a.points == b.points);
  CHECK(a.points != c.points);
  size_t right = 0;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const auto& p = a.points[i];
    CHECK(p[2] == 0.0);
    CHECK(std::abs(a.normals[i][2]) == Approx(1.0));
    const bool in_left = p[0] >= 0 && p[0] <= 1, in_right = p[0] >= 5 && p[0] <= 8;
    CHECK((in_left || in_right));
    right += in_right;
  }
  CHECK(double(right) / a.points.size() == Approx(0.75).margin(0.03));
}
