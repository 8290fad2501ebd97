// No silent misreads: a vertex line the reader cannot read is named with its
// line (never dropped, which would renumber every later face), a UTF-8 BOM is
// named, a binary STL whose header starts with "solid" is checked as binary,
// a non-finite texture coordinate is named, and a file name that is not
// UTF-8 does not break the JSON outputs.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../apps/cli_util.h"
#include "base/error.h"
#include "mesh/mesh.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;

namespace {

std::string load_error(const std::string& path) {
  try {
    seamgen::load_mesh(path);
  } catch (const seamgen::Error& e) {
    return e.what();
  }
  return "";
}

const char* kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

std::string binary_stl(const std::string& header, const std::vector<std::array<float, 9>>& tris) {
  std::string s = header;
  s.resize(80, ' ');
  const uint32_t n = static_cast<uint32_t>(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(normal), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}

}  // namespace

TEST_CASE("OBJ vertex lines the reader would drop are named with their line", "[robust][misread]") {
  struct Case {
    const char* line;
    const char* needle;
  };
  for (const Case c : {Case{"v 1e39 0 0", "'1e39'"}, Case{"v 0x1p3 0 0", "'0x1p3'"}, Case{"v 1 2", "three coordinates"},
                       Case{"v 1 zero 2", "'zero'"}, Case{"v nan 0 0", "'nan'"}}) {
    INFO(c.line);
    const std::string p = write("misread.obj", std::string("v 0 0 0\nv 1 0 0\n") + c.line + "\nv 0 1 0\nf 1 2 4\n");
    const std::string msg = load_error(p);
    CHECK(msg.find("line 3") != std::string::npos);
    CHECK(msg.find(c.needle) != std::string::npos);
  }
}

TEST_CASE("OBJ: a byte-order mark is named; tabs, CRLF and leading blanks still read", "[robust][misread]") {
  CHECK(load_error(write("bom.obj", std::string("\xEF\xBB\xBF") + kQuad)).find("byte-order mark") !=
        std::string::npos);
  const std::string p = write("ok.obj", "v\t0 0 0\r\n  v 1 0 0\r\nv 1 1 0 1.0\r\nv 0 1 0\r\nf 1 2 3\r\nf 1 3 4\r\n");
  const seamgen::InputMesh m = seamgen::load_mesh(p);
  CHECK(m.positions.size() == 4);
  CHECK(m.num_faces() == 2);
}

TEST_CASE("binary STL whose header starts with 'solid' is checked as binary", "[robust][misread]") {
  const float nan = std::nanf("");
  const std::string bad = write("solid_bin.stl", binary_stl("solid but binary", {{0, 0, 0, 1, 0, 0, 0, 1, 0},
                                                                                   {0, 0, 0, 1, 0, 0, nan, 1, 0}}));
  CHECK(load_error(bad).find("non-finite") != std::string::npos);
  const std::string good = write("solid_bin_ok.stl", binary_stl("solid but binary", {{0, 0, 0, 1, 0, 0, 0, 1, 0},
                                                                                       {1, 0, 0, 1, 1, 0, 0, 1, 0}}));
  CHECK(seamgen::load_mesh(good).num_faces() == 2);
}

TEST_CASE("a non-finite texture coordinate is named", "[robust][misread]") {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string msg = load_error(write("nan_uv.ply", head + "0 0 0 nan 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"));
  CHECK(msg.find("texture coordinate 'nan'") != std::string::npos);
  CHECK(msg.find("line 12") != std::string::npos);
  // Binary PLY: the number itself is NaN.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float vs[15] = {0, 0, 0, std::nanf(""), 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  bin.append(reinterpret_cast<const char*>(vs), sizeof vs);
  const unsigned char three = 3;
  const int32_t idx[3] = {0, 1, 2};
  bin.append(reinterpret_cast<const char*>(&three), 1);
  bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  CHECK(load_error(write("nan_uv_bin.ply", bin)).find("texture coordinate") != std::string::npos);
  // OBJ vt.
  CHECK(load_error(write("nan_vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt nan 1\nf 1/1 2/2 3/3\n"))
            .find("texture coordinate") != std::string::npos);
}

TEST_CASE("a file name that is not UTF-8 gives valid JSON outputs", "[robust][misread]") {
  const std::string name = std::string("caps\xff\xfe") + "ule.obj";
  const std::string in = dir() + "/" + name;
  fs::copy_file(kExample, in, fs::copy_options::overwrite_existing);
  const std::string seams = dir() + "/nonutf8.seams.json", report = dir() + "/nonutf8.report.json";
  const Run r = run("cut '" + in + "' --seams '" + seams + "' --report '" + report + "' -q");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_NOTHROW(nlohmann::json::parse(slurp(seams)));
  CHECK_NOTHROW(nlohmann::json::parse(slurp(report)));
  const Run s = run("seams '" + in + "' -o -");
  CHECK(s.code == 0);
  CHECK_NOTHROW(nlohmann::json::parse(s.out));
}
