// Robustness: bad and hostile inputs, each with its expected outcome.
//
// seamgen runs unattended over thousands of files, so every input must end in
// one of two ways: a valid Mesh with every repair counted in RepairReport, or
// one seamgen::Error whose one-line message names the file and the problem.
// All inputs are written here (nothing is downloaded); corpus/ holds the
// inputs the fuzz targets of tests/fuzz/ found, with their outcomes in
// corpus/EXPECTED.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.h"
#include "mesh/mesh.h"
#include "seamgen/weights.h"

namespace fs = std::filesystem;
using namespace seamgen;

namespace {

const std::string& dir() {
  static const std::string d = [] {
    std::string t = (fs::temp_directory_path() / "seamgen-robust-XXXXXX").string();
    return std::string(mkdtemp(t.data()));
  }();
  return d;
}

std::string write(const std::string& name, const std::string& bytes) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

template <class T>
std::string bytes_of(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}
std::string f32s(std::initializer_list<float> v) {
  std::string s;
  for (float x : v) s += bytes_of(x);
  return s;
}

// The outcome of load_mesh + build_mesh on a file.
struct Outcome {
  bool ok = false;
  std::string error;  // Error::what() when !ok
  ErrorCode code = ErrorCode::kInternal;
  RepairReport report;
  size_t triangles = 0;
};

Outcome load_build(const std::string& path) {
  Outcome o;
  try {
    const InputMesh in = load_mesh(path);
    const Mesh m = build_mesh(in, BuildOptions{}, &o.report);
    o.ok = true;
    o.triangles = m.num_tris();
    for (const auto& t : m.tris)
      for (int v : t) REQUIRE((v >= 0 && static_cast<size_t>(v) < m.num_vertices()));
  } catch (const Error& e) {
    o.error = e.what();
    o.code = e.code();
  }
  return o;
}

// The file fails with one line that names it and contains `needle`.
void expect_error(const std::string& path, const std::string& needle) {
  const Outcome o = load_build(path);
  INFO(path << " -> " << (o.ok ? "loaded: " + o.report.summary() : o.error));
  REQUIRE_FALSE(o.ok);
  CHECK(o.error.find(path) != std::string::npos);
  CHECK(o.error.find('\n') == std::string::npos);
  CHECK(o.error.find(needle) != std::string::npos);
}

Outcome expect_ok(const std::string& path) {
  const Outcome o = load_build(path);
  INFO(path << " -> " << o.error);
  REQUIRE(o.ok);
  CHECK(o.report.triangles == o.triangles);
  return o;
}

const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

std::string ply_header(const std::string& format, size_t nv, const std::string& nf,
                       const std::string& vprops = "property float x\nproperty float y\nproperty float z\n") {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(nv) + "\n" + vprops +
         "element face " + nf + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string binary_stl(const std::vector<std::array<float, 9>>& tris, uint32_t claimed) {
  std::string s(80, ' ');
  s.replace(0, 15, "seamgen robust ");
  s += bytes_of(claimed);
  for (const auto& t : tris) {
    s += f32s({0, 0, 1});
    for (float x : t) s += bytes_of(x);
    s += std::string(2, '\0');
  }
  return s;
}

std::string garbage(size_t n, uint64_t seed) {
  std::string s(n, '\0');
  for (auto& c : s) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    c = static_cast<char>(seed >> 56);
  }
  return s;
}

}  // namespace

TEST_CASE("empty and garbage files of every format fail with one clear line", "[robust][io]") {
  for (const char* ext : {"obj", "ply", "off", "stl", "OBJ"}) {
    SECTION(std::string("empty .") + ext) { expect_error(write(std::string("empty.") + ext, ""), "empty file"); }
  }
  // Binary garbage (no NUL-free text, no valid header) under each extension.
  expect_error(write("garbage.obj", garbage(4096, 1)), "no faces");
  expect_error(write("garbage.ply", garbage(4096, 2)), "cannot parse mesh");
  expect_error(write("garbage.off", garbage(4096, 3)), "cannot parse mesh");
  // No "solid", and 4096 bytes is not 84 + 50 x the count at byte 80.
  expect_error(write("garbage.stl", garbage(4096, 4)), "not a text STL (no 'solid') and not a binary STL");
  // Garbage that looks like a binary STL of 1000 triangles holding 4 bytes of data.
  expect_error(write("garbage_count.stl", garbage(80, 5) + bytes_of(uint32_t{1000}) + "abcd"),
               "its header claims 1000 triangles (50084 bytes) but the file has 88 bytes");
  expect_error(write("text.ply", "this is not a ply file\n"), "cannot parse mesh");
  expect_error(write("text.off", "this is not an off file\n"), "cannot parse mesh");
  expect_error(write("mesh.fbx", "Kaydara FBX Binary"), "unsupported format");
  expect_error(dir() + "/missing.obj", "no such file");
}

TEST_CASE("truncated binary STL and PLY fail or keep only what is there", "[robust][io]") {
  const std::array<float, 9> t1 = {0, 0, 0, 1, 0, 0, 0, 1, 0}, t2 = {1, 0, 0, 1, 1, 0, 0, 1, 0};
  SECTION("binary STL claiming 2 triangles, cut inside the second") {
    std::string s = binary_stl({t1, t2}, 2);
    s.resize(84 + 50 + 20);
    expect_error(write("cut.stl", s), "claims 2 triangles (184 bytes) but the file has 154 bytes");
  }
  SECTION("binary STL cut inside the header") { expect_error(write("cut_header.stl", std::string(40, 'x')), "too short for a binary STL"); }
  SECTION("binary PLY cut inside the face list") {
    std::string s = ply_header("binary_little_endian", 4, "2") + f32s({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    s += std::string("\x03", 1) + bytes_of(int32_t{0}) + bytes_of(int32_t{1}) + bytes_of(int32_t{2});
    s += std::string("\x03", 1) + bytes_of(int32_t{0});  // second face cut short
    expect_error(write("cut.ply", s), "the PLY header claims 2 face records, but the data ends after 1");
  }
  SECTION("binary PLY cut inside the vertex list") {
    std::string s = ply_header("binary_little_endian", 4, "2") + f32s({0, 0, 0, 1, 0});
    expect_error(write("cut_vertices.ply", s), "claims 4 vertex records, but the data ends after 1");
  }
}

TEST_CASE("face indices: out of range, zero and negative", "[robust][indices]") {
  const std::string tri = kTri;
  expect_error(write("range.obj", tri + "f 1 2 9\n"), "face 0 refers to vertex 8, but there are 3 vertices");
  // OBJ indices start at 1: 0 is no vertex (the reader hands -1 on).
  expect_error(write("zero.obj", tri + "f 0 1 2\n"), "refers to vertex -1");
  // Negative indices are relative to the vertices read so far: -1 is the last.
  {
    const Outcome o = expect_ok(write("relative.obj", tri + "f -3 -2 -1\n"));
    CHECK(o.triangles == 1);
  }
  expect_error(write("relative_far.obj", tri + "f -100 -2 -1\n"), "refers to vertex -97");
  expect_error(write("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), "refers to vertex 7");
  expect_error(write("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -5\n"), "refers to vertex -5");
  expect_error(write("range.ply", ply_header("ascii", 3, "1") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "refers to vertex 3");
  expect_error(write("negative.ply", ply_header("ascii", 3, "1") + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
               "refers to vertex -1");
  // A corner without a vertex index is malformed.
  expect_error(write("no_vertex.obj", tri + "vt 0 0\nf /1 2/1 3/1\n"), "line 5: face corner '/1' has no vertex index");
  expect_error(write("no_vertex_normal.obj", tri + "vn 0 0 1\nf //1 2//1 3//1\n"), "has no vertex index");
}

TEST_CASE("NaN and Inf positions fail in every format, text and binary", "[robust][finite]") {
  expect_error(write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "line 2: vertex coordinate 'nan' is not a finite number");
  expect_error(write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n"), "not a finite number");
  expect_error(write("huge.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"), "not a finite number");
  expect_error(write("nan.off", "OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n"), "line 4: vertex coordinate 'NaN'");
  // Beyond float range.
  expect_error(write("overflow.off", "OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n"), "not a finite number");
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  expect_error(write("nan_bin.stl", binary_stl({{0, 0, 0, nan, 0, 0, 0, 1, 0}}, 1)),
               "triangle 0 has a non-finite vertex coordinate");
  expect_error(write("inf_bin.stl", binary_stl({{0, 0, 0, 1, 0, 0, 0, inf, 0}}, 1)),
               "triangle 0 has a non-finite vertex coordinate");
  expect_error(write("nan_bin.ply", ply_header("binary_little_endian", 3, "1") + f32s({0, 0, 0, 1, 0, 0, 0, nan, 0}) +
                                        "\x03" + bytes_of(int32_t{0}) + bytes_of(int32_t{1}) + bytes_of(int32_t{2})),
               "non-finite coordinate");
  expect_error(write("inf_bin.off", std::string("OFF BINARY\n") + bytes_of(uint32_t{3}) + bytes_of(uint32_t{1}) +
                                        bytes_of(uint32_t{0}) + f32s({0, 0, 0, 1, 0, 0, 0, 1, inf}) +
                                        bytes_of(uint32_t{3}) + bytes_of(uint32_t{0}) + bytes_of(uint32_t{1}) +
                                        bytes_of(uint32_t{2})),
               "non-finite coordinate");
  // Named with its line, never dropped without a word.
  expect_error(write("nan.ply", ply_header("ascii", 3, "1") + "0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n"),
               "line 12: vertex coordinate 'nan' is not a finite number");
  expect_error(write("inf.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                "vertex inf 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"),
               "line 5: vertex coordinate 'inf' is not a finite number");
}

TEST_CASE("degenerate, duplicate, non-manifold and isolated elements are repaired and counted", "[robust][repair]") {
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  SECTION("a single triangle") {
    const Outcome o = expect_ok(write("single.obj", std::string(kTri) + "f 1 2 3\n"));
    CHECK(o.triangles == 1);
    CHECK(o.report.degenerate_faces == 0);
    CHECK(o.report.input_faces == 1);
  }
  SECTION("zero-area faces: collinear, repeated corner, all corners equal") {
    const Outcome o = expect_ok(write("zero_area.obj", quad + "v 2 0 0\nv 0 0 0\n"
                                                               "f 1 2 3\nf 1 2 5\nf 1 1 3\nf 1 6 2\n"));
    CHECK(o.triangles == 1);
    CHECK(o.report.degenerate_faces == 3);  // collinear 1-2-5, 1 1 3 and 1 6 2 (6 welds onto 1)
    CHECK(o.report.welded_vertices == 1);
  }
  SECTION("only degenerate faces") {
    expect_error(write("all_degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 3 2 1\n"), "no non-degenerate face");
  }
  SECTION("duplicate and back-face copies") {
    const Outcome o = expect_ok(write("dup.obj", quad + "f 1 2 3\nf 2 3 1\nf 1 2 3\nf 3 2 1\nf 1 3 4\n"));
    CHECK(o.triangles == 2);
    CHECK(o.report.duplicate_faces == 2);
    CHECK(o.report.double_sided_faces == 1);
  }
  SECTION("an edge with three faces") {
    const Outcome o = expect_ok(write("fin.obj", "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
                                                   "f 1 2 3\nf 2 1 4\nf 1 2 5\n"));
    CHECK(o.triangles == 3);
    CHECK(o.report.nonmanifold_edges == 1);
    CHECK(o.report.changed_topology());
  }
  SECTION("two fans through one vertex (bow tie)") {
    const Outcome o = expect_ok(write("bowtie.obj", "v 0 0 0\nv 1 1 0\nv 1 -1 0\nv -1 1 0\nv -1 -1 0\n"
                                                      "f 1 3 2\nf 1 4 5\n"));
    CHECK(o.triangles == 2);
    CHECK(o.report.split_vertices == 1);
  }
  SECTION("isolated vertices") {
    const Outcome o = expect_ok(write("isolated.obj", quad + "v 5 5 5\nv -3 2 1\nf 1 2 3\n"));
    CHECK(o.triangles == 1);
    CHECK(o.report.unreferenced_vertices == 3);
    CHECK(o.report.input_vertices == 6);
  }
  SECTION("a polygon repeating a corner, and a face of two corners") {
    const Outcome o = expect_ok(write("repeat.obj", quad + "f 1 2 3 3 4\nf 1 2\n"));
    CHECK(o.triangles == 2);
    CHECK(o.report.degenerate_faces >= 1);
  }
}

TEST_CASE("enormous element counts in a header with little data", "[robust][counts]") {
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  SECTION("PLY text: element face 4000000000") {
    expect_error(write("huge_faces.ply", ply_header("ascii", 3, "4000000000") + verts + "3 0 1 2\n"),
                 "the PLY header claims 4000000000 face records, but the data ends after 1");
  }
  SECTION("PLY binary: element face 4000000000") {
    expect_error(write("huge_faces_bin.ply", ply_header("binary_little_endian", 3, "4000000000") +
                                                 f32s({0, 0, 0, 1, 0, 0, 0, 1, 0})),
                 "the PLY header claims 4000000000 face records, but the data ends after 0");
  }
  SECTION("PLY binary: element vertex 4000000000") {
    std::string h = ply_header("binary_little_endian", 3, "1");
    h.replace(h.find("vertex 3"), 8, "vertex 4000000000");
    expect_error(write("huge_vertices_bin.ply", h + f32s({0, 0, 0})), "claims 4000000000 vertex records");
  }
  SECTION("PLY: a face list claiming 4000000000 corners") {
    expect_error(write("huge_list.ply", ply_header("ascii", 3, "1") + verts + "4000000000 0 1 2\n"),
                 "claims 1 face records, but the data ends after 0");
    std::string b = ply_header("binary_little_endian", 3, "1");
    b.replace(b.find("list uchar int"), 14, "list int int");
    expect_error(write("huge_list_bin.ply", b + f32s({0, 0, 0, 1, 0, 0, 0, 1, 0}) + bytes_of(uint32_t{4000000000u}) +
                                                bytes_of(int32_t{0}) + bytes_of(int32_t{1}) + bytes_of(int32_t{2})),
                 "claims 1 face records, but the data ends after 0");
    std::string u = ply_header("ascii", 3, "1");
    u.replace(u.find("list uchar int"), 14, "list uint int");
    expect_error(write("list_uint.ply", u + verts + "3 0 1 2\n"), "line 8: PLY list count type 'uint' is not supported");
  }
  SECTION("OFF: 4000000000 faces") {
    expect_error(write("huge_faces.off", "OFF\n3 4000000000 0\n" + verts + "3 0 1 2\n"),
                 "line 7: the OFF header claims 4000000000 faces, but the file ends after 1");
  }
  SECTION("OFF: 4000000000 vertices") {
    expect_error(write("huge_vertices.off", "OFF\n4000000000 1 0\n" + verts + "3 0 1 2\n"),
                 "the OFF header claims 4000000000 vertices, but the file ends after 4");
  }
  SECTION("OFF: a face claiming 4000000000 corners") {
    expect_error(write("huge_corners.off", "OFF\n3 1 0\n" + verts + "4000000000 0 1 2\n"),
                 "face 0 claims 4000000000 corners, but the file ends after 3");
  }
  SECTION("OFF: a negative count") {
    expect_error(write("negative_count.off", "OFF\n3 -1 0\n" + verts + "3 0 1 2\n"), "expected the OFF face count, found '-1'");
  }
  SECTION("OFF: a comment before the counts") {
    expect_error(write("comment.off", "OFF\n# made by hand\n3 1 0\n" + verts + "3 0 1 2\n"),
                 "line 2: expected the OFF vertex count, found '#'");
  }
  SECTION("OFF: counts on the header line") {
    expect_error(write("header_counts.off", "OFF 3 1 0\n" + verts + "3 0 1 2\n"), "must be on the line after 'OFF'");
  }
  SECTION("binary OFF: 4000000000 vertices and faces") {
    const std::string counts = bytes_of(uint32_t{4000000000u}) + bytes_of(uint32_t{4000000000u}) + bytes_of(uint32_t{0});
    expect_error(write("huge_bin.off", "OFF BINARY\n" + counts + f32s({0, 0, 0})), "claims 4000000000 vertices");
    const std::string faces = bytes_of(uint32_t{3}) + bytes_of(uint32_t{4000000000u}) + bytes_of(uint32_t{0}) +
                              f32s({0, 0, 0, 1, 0, 0, 0, 1, 0}) + bytes_of(uint32_t{3}) + bytes_of(uint32_t{0}) +
                              bytes_of(uint32_t{1}) + bytes_of(uint32_t{2});
    expect_error(write("huge_bin_faces.off", "OFF BINARY\n" + faces), "claims 4000000000 faces, but the file ends after 1");
  }
  SECTION("binary STL: 4000000000 triangles claimed, one present") {
    expect_error(write("huge.stl", binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}}, 4000000000u)),
                 "its header claims 4000000000 triangles");
  }
}

TEST_CASE("very long lines", "[robust][long]") {
  SECTION("a 4 MB comment and a 1 MB object name") {
    const Outcome o = expect_ok(write("long_comment.obj", "# " + std::string(4 << 20, 'x') + "\no " +
                                                              std::string(1 << 20, 'n') + "\n" + kTri + "f 1 2 3\n"));
    CHECK(o.triangles == 1);
  }
  SECTION("a vertex line with 200000 extra numbers") {
    std::string v = "v 0 0 0";
    for (int i = 0; i < 200000; ++i) v += " 1.5";
    const Outcome o = expect_ok(write("long_vertex.obj", v + "\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    CHECK(o.triangles == 1);
  }
  SECTION("a polygon of 20000 corners on one line") {
    const int n = 20000;
    std::ostringstream s, f;
    f << 'f';
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      s << "v " << std::cos(a) << ' ' << std::sin(a) << " 0\n";
      f << ' ' << (i + 1);
    }
    const Outcome o = expect_ok(write("long_face.obj", s.str() + f.str() + "\n"));
    CHECK(o.report.polygons_triangulated == 1);
    CHECK(o.triangles + o.report.degenerate_faces == n - 2);
  }
  SECTION("a 2 MB garbage OFF line where a vertex should be") {
    expect_error(write("long.off", "OFF\n3 1 0\n" + std::string(2 << 20, 'z') + "\n1 0 0\n0 1 0\n3 0 1 2\n"),
                 "is not a finite number");
  }
}

TEST_CASE("a 100k-triangle sphere loads and builds within a few seconds", "[robust][large]") {
  // UV sphere: 320 segments x 160 rings = 101760 triangles.
  const int seg = 320, rings = 160;
  std::ostringstream s;
  s << "v 0 0 1\n";
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < seg; ++k) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * k / seg;
      s << "v " << std::sin(th) * std::cos(ph) << ' ' << std::sin(th) * std::sin(ph) << ' ' << std::cos(th) << '\n';
    }
  s << "v 0 0 -1\n";
  auto id = [&](int r, int k) { return 2 + (r - 1) * seg + (k % seg); };  // 1-based, rings 1..rings-1
  const int south = 2 + (rings - 1) * seg;
  for (int k = 0; k < seg; ++k) s << "f 1 " << id(1, k) << ' ' << id(1, k + 1) << '\n';
  for (int r = 1; r + 1 < rings; ++r)
    for (int k = 0; k < seg; ++k) {
      s << "f " << id(r, k) << ' ' << id(r + 1, k) << ' ' << id(r + 1, k + 1) << '\n';
      s << "f " << id(r, k) << ' ' << id(r + 1, k + 1) << ' ' << id(r, k + 1) << '\n';
    }
  for (int k = 0; k < seg; ++k) s << "f " << south << ' ' << id(rings - 1, k + 1) << ' ' << id(rings - 1, k) << '\n';
  const std::string path = write("sphere.obj", s.str());
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = expect_ok(path);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("100k-triangle sphere: load_mesh + build_mesh in " << secs << " s");
  CHECK(o.triangles == static_cast<size_t>(2 * seg * (rings - 1)));
  CHECK(o.report.degenerate_faces == 0);
  CHECK(o.report.flipped_faces == 0);
  CHECK(!o.report.changed_topology());
#ifdef NDEBUG
  CHECK(secs < 5.0);  // about 1 s in a Release build on a loaded 2-core machine
#else
  CHECK(secs < 60.0);  // unoptimized builds only need to finish
#endif
}

TEST_CASE("truncated and bit-flipped weights files return errors, never throw", "[robust][weights]") {
  using weights::WeightsFile;
  using weights::OpenOptions;
  const std::string good = slurp(std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/golden/model.sgw");
  REQUIRE(good.size() > 1024);
  REQUIRE(WeightsFile::from_bytes(good.data(), good.size()).ok());
  SECTION("truncated at many lengths") {
    for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{8}, size_t{63}, size_t{64}, size_t{65}, size_t{200},
                     good.size() / 2, good.size() - 1}) {
      const auto wf = WeightsFile::from_bytes(good.data(), n);
      INFO("length " << n);
      REQUIRE_FALSE(wf.ok());
      CHECK_FALSE(wf.status().message().empty());
      CHECK(wf.status().message().find('\n') == std::string::npos);
    }
    const std::string p = write("truncated.sgw", good.substr(0, good.size() - 100));
    const auto wf = WeightsFile::open(p);
    REQUIRE_FALSE(wf.ok());
    CHECK(wf.status().code() == weights::ErrorCode::truncated);
    CHECK(wf.status().message().find("truncated.sgw") != std::string::npos);
  }
  SECTION("one bit flipped anywhere") {
    // Every byte of the header and tables, then a stride through the data.
    std::vector<size_t> at;
    for (size_t i = 0; i < std::min<size_t>(good.size(), 2048); ++i) at.push_back(i);
    for (size_t i = 2048; i < good.size(); i += 997) at.push_back(i);
    for (size_t i : at) {
      std::string bad = good;
      bad[i] = static_cast<char>(bad[i] ^ (1 << (i % 8)));
      INFO("bit " << (i % 8) << " of byte " << i);
      const auto wf = WeightsFile::from_bytes(bad.data(), bad.size());
      REQUIRE_FALSE(wf.ok());  // the checksum covers every byte but its own field
      CHECK_FALSE(wf.status().message().empty());
      // Without the checksum the file must still either validate or say why.
      OpenOptions opt;
      opt.verify_checksum = false;
      const auto loose = WeightsFile::from_bytes(bad.data(), bad.size(), opt);
      if (loose.ok()) {
        std::ostringstream out;
        weights::describe(*loose, out);
        CHECK_FALSE(out.str().empty());
      } else {
        CHECK_FALSE(loose.status().message().empty());
      }
    }
    std::string bad = good;
    bad[good.size() - 3] ^= 0x10;
    const auto wf = WeightsFile::open(write("flipped.sgw", bad));
    REQUIRE_FALSE(wf.ok());
    CHECK(wf.status().code() == weights::ErrorCode::bad_checksum);
  }
}

TEST_CASE("regression inputs found by fuzzing give their recorded outcome", "[robust][corpus]") {
  // corpus/EXPECTED: "<file> ok" or "<file> error <text in the message>".
  const std::string corpus = SEAMGEN_ROBUSTNESS_CORPUS;
  std::map<std::string, std::string> expected;
  std::ifstream list(corpus + "/EXPECTED");
  REQUIRE(list);
  std::string line;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string name, rest;
    ls >> name;
    std::getline(ls, rest);
    rest.erase(0, rest.find_first_not_of(' '));
    expected[name] = rest;
  }
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    const std::string name = e.path().filename().string();
    if (name == "EXPECTED") continue;
    ++files;
    INFO(name);
    REQUIRE(expected.count(name));
    const std::string& want = expected[name];
    if (e.path().extension() == ".sgw") {
      const std::string b = slurp(e.path().string());
      const auto wf = weights::WeightsFile::from_bytes(b.data(), b.size(), {false, false});
      if (want == "ok") {
        REQUIRE(wf.ok());
        std::ostringstream out;
        weights::describe(*wf, out);
      } else {
        REQUIRE_FALSE(wf.ok());
        CHECK(wf.status().message().find(want.substr(6)) != std::string::npos);
      }
      continue;
    }
    const Outcome o = load_build(e.path().string());
    INFO((o.ok ? "loaded: " + o.report.summary() : o.error));
    if (want == "ok") {
      CHECK(o.ok);
    } else {
      REQUIRE(want.rfind("error ", 0) == 0);
      REQUIRE_FALSE(o.ok);
      CHECK(o.error.find(want.substr(6)) != std::string::npos);
      CHECK(o.error.find('\n') == std::string::npos);
    }
  }
  CHECK(files == expected.size());
}

// ---------------------------------------------------------------------------
// The CLI on bad input: exit 1, one line on stderr, no output file.

namespace {

struct Run {
  int code;
  std::string out, err;
};

Run run_cli(const std::string& args) {
  const std::string bin = std::string(SEAMGEN_BINARY_DIR) + "/seamgen";
  const std::string o = dir() + "/cli.stdout", e = dir() + "/cli.stderr";
  const int st = std::system((bin + " " + args + " >" + o + " 2>" + e).c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

}  // namespace

TEST_CASE("seamgen seams and cut on bad input: exit 1, one line, no output written", "[robust][cli]") {
  const std::string tri = kTri;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {write("cli_empty.obj", ""), "empty file"},
      {write("cli_garbage.ply", garbage(2048, 9)), "cannot parse mesh"},
      {write("cli_nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n"), "not a finite number"},
      {write("cli_range.obj", tri + "vt 0 0\nf 1/1 2/1 9/1\n"), "refers to vertex 8"},
      {write("cli_no_vertex.obj", tri + "vt 0 0\nf /1 2/1 3/1\n"), "has no vertex index"},
      {write("cli_huge.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "claims 4000000000 faces"},
  };
  for (const auto& [in, needle] : cases) {
    for (const char* cmd : {"seams", "cut"}) {
      const std::string out = dir() + "/cli_out_" + cmd + "_" + fs::path(in).stem().string() +
                              (std::string(cmd) == "cut" ? ".obj" : ".json");
      fs::remove(out);
      const Run r = run_cli(std::string(cmd) + " " + in + " -o " + out);
      INFO(cmd << " " << in << ": rc " << r.code << ", stderr: " << r.err);
      CHECK(r.code == 1);
      CHECK(r.err.rfind("seamgen: error: ", 0) == 0);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
      CHECK(r.err.find(needle) != std::string::npos);
      CHECK_FALSE(fs::exists(out));
    }
  }
}
