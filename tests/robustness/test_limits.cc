// Limits, so that tiny files cannot take the machine: deeply nested glTF
// JSON, accessors without data referenced many times, material files and
// weights files that are devices or FIFOs, and two batches on one output
// folder.
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../apps/cli_util.h"
#include "../gltf/gltf_fixture.h"
#include "base/error.h"
#include "io/gltf_io.h"
#include "mesh/mesh.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;

namespace {

std::string gltf_error(const std::string& path) {
  try {
    seamgen::GltfAsset::read(path);
  } catch (const seamgen::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("glTF JSON nested 20,000 deep is refused, not a stack overflow", "[robust][limits][gltf]") {
  const gltf_test::Builder b = gltf_test::test_scene(gltf_test::kUShort);
  for (const char* open : {"[", "{\"a\":"}) {
    gltf_test::json j = gltf_test::json::parse(b.gltf());
    j["extras"] = "HOLE";
    std::string text = j.dump();
    std::string deep;
    for (int i = 0; i < 20000; ++i) deep += open;
    deep += "1";
    for (int i = 0; i < 20000; ++i) deep += open[0] == '[' ? "]" : "}";
    const size_t at = text.find("\"HOLE\"");
    text = text.substr(0, at) + deep + text.substr(at + 6);
    const std::string p = write("deep.gltf", text);
    CHECK(gltf_error(p).find("nested deeper than 64") != std::string::npos);
    // The same through the CLI: one line, exit 1, no output.
    const Run r = run("cut '" + p + "' -o '" + dir() + "/deep_out.gltf' -q");
    check_one_line_error(r, "nested deeper");
    CHECK_FALSE(fs::exists(dir() + "/deep_out.gltf"));
  }
}

TEST_CASE("glTF extras nested 60 deep are kept and written quickly", "[robust][limits][gltf]") {
  const gltf_test::Builder b = gltf_test::test_scene(gltf_test::kUShort);
  gltf_test::json j = gltf_test::json::parse(b.gltf());
  gltf_test::json x = {{"leaf", 1}};
  for (int i = 0; i < 60; ++i) {
    gltf_test::json y = {{"a", x}};
    const std::string filler(20, 'x');
    for (const char* key : {"p0", "p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8", "p9"}) y[key] = filler;
    x = y;
  }
  j["extras"] = x;
  const std::string p = write("deep_ok.gltf", j.dump());
  const auto t0 = std::chrono::steady_clock::now();
  const Run r = run("cut '" + p + "' -o '" + dir() + "/deep_ok_out.gltf' -q");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(s < 10.0);
  const auto out = gltf_test::json::parse(slurp(dir() + "/deep_ok_out.gltf"));
  CHECK(out["extras"] == x);
}

TEST_CASE("accessors without a buffer view fill at most 64 MiB per asset", "[robust][limits][gltf]") {
  gltf_test::Builder b = gltf_test::test_scene(gltf_test::kUShort);
  // A POSITION accessor of 4,000,000 zero vertices (48 MB) from every
  // primitive: each alone is under the budget, all of them together not.
  b.j["accessors"].push_back({{"componentType", gltf_test::kFloat}, {"count", 4000000}, {"type", "VEC3"},
                              {"min", {0, 0, 0}}, {"max", {0, 0, 0}}});
  const int zero = static_cast<int>(b.j["accessors"].size()) - 1;
  for (auto& m : b.j["meshes"])
    for (auto& prim : m["primitives"]) {
      prim["attributes"] = {{"POSITION", zero}};
      prim.erase("indices");
    }
  const std::string msg = gltf_error(write("zeros.gltf", b.gltf()));
  INFO(msg);
  CHECK(msg.find("64 MiB") != std::string::npos);
}

TEST_CASE("material and weights files must be regular files", "[robust][limits]") {
  // mtllib naming a device or a FIFO: the OBJ reader never opens material
  // files, so neither is read (nor blocks) and the mesh loads.
  const std::string d = dir() + "/mtl";
  fs::create_directories(d);
  fs::remove(d + "/zero.mtl");
  fs::create_symlink("/dev/zero", d + "/zero.mtl");
  std::ofstream(d + "/a.obj") << "mtllib zero.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  CHECK(seamgen::load_mesh(d + "/a.obj").num_faces() == 1);
  // A FIFO as material file (never opened) and as --weights (refused at
  // once, not blocking).
  fs::remove(d + "/pipe.mtl");
  REQUIRE(mkfifo((d + "/pipe.mtl").c_str(), 0600) == 0);
  std::ofstream(d + "/b.obj") << "mtllib pipe.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  CHECK(seamgen::load_mesh(d + "/b.obj").num_faces() == 1);
  const auto t0 = std::chrono::steady_clock::now();
  const Run r = run("cut '" + kExample + "' --weights '" + d + "/pipe.mtl' -o '" + d + "/out.obj' -q");
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 20.0);
  check_one_line_error(r, "not a regular file");
  // A material file that is a regular file is fine.
  std::ofstream(d + "/ok.mtl") << "newmtl m\nKd 1 1 1\n";
  std::ofstream(d + "/c.obj") << "mtllib ok.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  CHECK(seamgen::load_mesh(d + "/c.obj").num_faces() == 1);
}

TEST_CASE("more charts than the margin leaves room for: packed with a smaller margin, said so", "[robust][limits]") {
  // 3,000 separate triangles with --margin 0.05: each chart needs at least a
  // 0.05 x 0.05 square, 7.5 times the atlas. The cut used to fail after
  // minutes ("charts could not be packed", no file named).
  const std::string d = dir() + "/many";
  fs::create_directories(d);
  {
    std::ofstream f(d + "/tris.obj");
    const int n = 3000;
    for (int i = 0; i < n; ++i) {
      const double x = (i % 60) * 2.0, y = (i / 60) * 2.0;
      f << "v " << x << " " << y << " 0\nv " << x + 1 << " " << y << " 0\nv " << x << " " << y + 1 << " 0.3\n";
    }
    for (int i = 0; i < n; ++i) f << "f " << 3 * i + 1 << " " << 3 * i + 2 << " " << 3 * i + 3 << "\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Run r = run("cut '" + d + "/tris.obj' -o '" + d + "/out.obj' --report '" + d + "/r.json' --margin 0.05");
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 60.0);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("seamgen: warning: " + d + "/tris.obj: atlas: 3000 charts do not fit with margin 0.05; packed with") !=
        std::string::npos);
  const auto rep = nlohmann::json::parse(slurp(d + "/r.json"));
  CHECK(rep["atlas"]["charts"] == 3000);
  CHECK(rep["atlas"]["margin"] == 0.05);
  CHECK(rep["atlas"]["margin_used"].get<double>() <= 0.05 / 4);  // 3,000 squares of 0.025 would not fit
  CHECK(rep["atlas"]["margin_used"].get<double>() > 0.0);
  CHECK(rep["metrics"]["validity"]["valid"] == true);
  // No chart is cut: lone triangles have no interior edge (the model is not run on them).
  CHECK(rep["atlas"]["input_seam_edges"] == 0);
}

TEST_CASE("a second batch on the same output folder is refused and leaves the log whole", "[robust][limits][batch]") {
  const std::string in = dir() + "/lock_in", out = dir() + "/lock_out";
  fs::remove_all(in);
  fs::remove_all(out);
  fs::create_directories(in);
  fs::create_directories(out);
  fs::copy_file(kExample, in + "/a.obj");
  // Hold the log's lock the way a running batch does.
  std::ofstream(out + "/batch.jsonl") << "{\"line\": \"of the running batch\"}\n";
  const int fd = ::open((out + "/batch.jsonl").c_str(), O_RDONLY);
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX) == 0);
  const Run r = run("batch '" + in + "' --out '" + out + "' -q");
  CHECK(r.code == 1);
  CHECK(r.err.find("another seamgen batch") != std::string::npos);
  CHECK(slurp(out + "/batch.jsonl") == "{\"line\": \"of the running batch\"}\n");
  ::close(fd);
  // Once the lock is free, the batch runs (and truncates the old log).
  const Run r2 = run("batch '" + in + "' --out '" + out + "' -q");
  CHECK(r2.code == 0);
  CHECK(slurp(out + "/batch.jsonl").find("of the running batch") == std::string::npos);
}
