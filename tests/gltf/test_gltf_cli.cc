// `seamgen cut` and `seamgen eval` on glTF files end to end: the learned
// model's seams, written back into the asset; errors leave no output behind.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../apps/cli_util.h"
#include "atlas/uv_overlap.h"
#include "io/gltf_io.h"
#include "gltf_fixture.h"
#include "round_trip.h"

namespace fs = std::filesystem;
using seamgen_cli_test::check_one_line_error;
using seamgen_cli_test::dir;
using seamgen_cli_test::Run;
using seamgen_cli_test::run;
using seamgen_cli_test::write;
using namespace gltf_test;

namespace {

// The test scene with TEXCOORD_0 on every primitive (so --uv-set 1 is allowed).
Builder scene_with_uvs() {
  Builder b = test_scene(kUShort);
  b.j["meshes"][1]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.floats(std::vector<float>(48, 0.25f), "VEC2", 2);
  b.j["meshes"][2]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.floats({0, 0, 1, 0, 0, 1, 1, 1}, "VEC2", 2);
  b.j["meshes"][2]["primitives"][1]["attributes"]["TEXCOORD_0"] = b.floats(std::vector<float>(16, 0.5f), "VEC2", 2);
  return b;
}

}  // namespace

TEST_CASE("seamgen cut in.gltf|glb -o out.gltf|glb: the asset with the model's UVs", "[gltf][cli]") {
  const Builder b = test_scene(kUInt);
  const std::string in_gltf = write("cli-in.gltf", b.gltf()), in_glb = write("cli-in.glb", b.glb());
  for (const auto& [in, out] : std::vector<std::pair<std::string, std::string>>{
           {in_gltf, dir() + "/cli-out.glb"}, {in_glb, dir() + "/cli-out.gltf"}}) {
    INFO(in << " -> " << out);
    const std::string report = dir() + "/cli-report.json";
    const Run r = run("cut " + in + " -o " + out + " --report " + report);
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(r.err.find("3 meshes") != std::string::npos);
    const File fa = load(in), fb = load(out);
    check_round_trip(fa, fb, 0);
    CHECK((slurp_file(out).compare(0, 4, "glTF") == 0) == (out.back() == 'b'));
    const json rep = json::parse(slurp_file(report));
    REQUIRE(rep["meshes"].size() == 3);
    CHECK(rep["meshes"][0]["name"] == "cube");
    CHECK(rep["meshes"][0]["instances"] == 2);
    CHECK(rep["meshes"][2]["triangles"] == 14);
    for (const json& m : rep["meshes"]) CHECK(m["metrics"]["validity"]["valid"] == true);
    CHECK(rep["gltf"]["primitives_rewritten"] == 4);
    CHECK(rep["gltf"]["uv_set"] == 0);
    // seamgen's own metrics on the written UVs: every mesh valid.
    const Run e = run("eval --json " + out);
    REQUIRE(e.code == 0);
    const json ej = json::parse(e.out);
    REQUIRE(ej["meshes"].size() == 3);
    for (const json& m : ej["meshes"]) {
      CHECK(m["has_uv"] == true);
      CHECK(m["input_faces_without_uv"] == 0);
      CHECK(m["metrics"]["validity"]["valid"] == true);
    }
  }
}

TEST_CASE("seamgen cut --uv-set 1 keeps TEXCOORD_0 byte for byte", "[gltf][cli]") {
  const std::string in = write("cli-uv1.glb", scene_with_uvs().glb());
  const std::string out = dir() + "/cli-uv1-out.glb";
  const Run r = run("cut " + in + " -o " + out + " --uv-set 1 -q");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const File fa = load(in), fb = load(out);
  check_round_trip(fa, fb, 1);  // compares TEXCOORD_0 per corner
  // eval reads the set it is told to.
  const json e1 = json::parse(run("eval --json --uv-set 1 " + out).out);
  for (const json& m : e1["meshes"]) CHECK(m["metrics"]["validity"]["valid"] == true);
  const json e0 = json::parse(run("eval --json " + out).out);
  CHECK(e0["uv_set"] == 0);
  CHECK(e0["meshes"].size() == 3);
}

TEST_CASE("seamgen cut on glTF: errors are one line and leave no output", "[gltf][cli][errors]") {
  const Builder b = test_scene(kUShort);
  const std::string out = dir() + "/err-out.glb";
  fs::remove(out);
  // Truncated .glb.
  const std::string glb = b.glb();
  check_one_line_error(run("cut " + write("trunc.glb", glb.substr(0, glb.size() / 2)) + " -o " + out), "trunc.glb");
  CHECK_FALSE(fs::exists(out));
  // A buffer URI that points nowhere: tinygltf's message names it.
  json j = json::parse(b.gltf());
  j["buffers"][0]["uri"] = "no-such-buffer.bin";
  check_one_line_error(run("cut " + write("baduri.gltf", j.dump()) + " -o " + out), "no-such-buffer.bin");
  CHECK_FALSE(fs::exists(out));
  // A UV set that would leave a gap.
  const std::string good = write("good.gltf", b.gltf());
  check_one_line_error(run("cut " + good + " -o " + out + " --uv-set 2"), "TEXCOORD");
  CHECK_FALSE(fs::exists(out));
  // glTF in, OBJ out; OBJ in, glTF out; options that need one mesh.
  check_one_line_error(run("cut " + good + " -o " + dir() + "/x.obj"), ".gltf or .glb");
  check_one_line_error(run("cut " + std::string(SEAMGEN_SOURCE_DIR) + "/apps/examples/capsule.obj -o " + out),
                       "glTF");
  check_one_line_error(run("cut " + good + " -o " + out + " --preview " + dir() + "/p.png"), "glTF");
  CHECK_FALSE(fs::exists(out));
  CHECK_FALSE(fs::exists(dir() + "/x.obj"));
  // eval: a glTF without any UV set is an error too.
  Builder nouv = test_scene(kUShort);
  nouv.j["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_0");
  check_one_line_error(run("eval " + write("nouv.gltf", nouv.gltf())), "no mesh has TEXCOORD_0");
}

TEST_CASE("a glTF written into another folder keeps its textures: image URIs rebased", "[gltf][cli][materials]") {
  const fs::path in_dir = fs::path(dir()) / "tex-in", out_dir = fs::path(dir()) / "tex-out" / "deep";
  fs::create_directories(in_dir / "textures");
  fs::create_directories(out_dir);
  write("tex-in/textures/wood grain.png", "not really a png");
  Builder b = test_scene(kUShort);
  b.j["images"] = json::array({{{"uri", "textures/wood%20grain.png"}},
                               {{"uri", "data:image/png;base64,AAAA"}}});
  b.j["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
  const fs::path in = in_dir / "asset.gltf";
  std::ofstream(in) << b.gltf();
  // Next to the input: the URIs as they were.
  const fs::path same = in_dir / "asset_uv.gltf";
  REQUIRE(run("cut -q " + in.string() + " -o " + same.string()).code == 0);
  const json j_same = json::parse(slurp_file(same.string()));
  CHECK(j_same["images"][0]["uri"] == "textures/wood%20grain.png");
  // Elsewhere: the relative URI resolves from the new folder; data: URIs stay.
  const fs::path moved = out_dir / "asset_uv.gltf";
  const Run r = run("cut -q " + in.string() + " -o " + moved.string());
  INFO(r.err);
  REQUIRE(r.code == 0);
  const json j = json::parse(slurp_file(moved.string()));
  const std::string uri = j["images"][0]["uri"];
  CHECK(uri == "../../tex-in/textures/wood%20grain.png");
  std::string decoded;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size()) {
      decoded += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      decoded += uri[i];
    }
  }
  CHECK(fs::exists(out_dir / decoded));
  CHECK(j["images"][1]["uri"].get<std::string>().rfind("data:image/png;base64,", 0) == 0);
}

TEST_CASE("seamgen eval --preview draws a glTF asset's meshes together", "[gltf][cli][preview]") {
  const std::string in = write("prev_scene.gltf", scene_with_uvs().gltf());
  const std::string png = dir() + "/prev_scene.png";
  const Run r = run("eval " + in + " -o " + dir() + "/prev_scene.txt --preview " + png);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string bytes = slurp_file(png);
  CHECK(bytes.rfind("\x89PNG", 0) == 0);
  CHECK(bytes.size() > 5000);
}

TEST_CASE("seamgen cut: glTF meshes that share a material share one atlas, --atlas-per-mesh gives one each",
          "[gltf][cli][materials]") {
  // The test scene with the strip mesh's primitives on the cube's material 0:
  // meshes 0 and 2 draw from one texture, mesh 1 (material 1) from another.
  Builder b = test_scene(kUShort);
  for (auto& prim : b.j["meshes"][2]["primitives"]) prim["material"] = 0;
  const std::string in = write("shared-in.gltf", b.gltf());
  // The UV triangles of a written glTF mesh, read back by seamgen's reader.
  auto uv_tris = [](const std::string& path, size_t mesh) {
    const seamgen::GltfAsset a = seamgen::GltfAsset::read(path);
    const seamgen::InputMesh& s = a.meshes()[mesh].soup;
    std::vector<std::array<seamgen::Vec2, 3>> tris;
    for (size_t f = 0; f < s.num_faces(); ++f) {
      REQUIRE(s.face_size(f) == 3);
      const uint32_t c = s.face_offsets[f];
      tris.push_back({s.corner_uv[c], s.corner_uv[c + 1], s.corner_uv[c + 2]});
    }
    return tris;
  };
  // Pairs (one triangle of mesh a, one of mesh b) whose UV interiors overlap.
  auto overlaps = [](const std::vector<std::array<seamgen::Vec2, 3>>& a,
                     const std::vector<std::array<seamgen::Vec2, 3>>& b) {
    size_t n = 0;
    for (const auto& s : a)
      for (const auto& t : b) n += seamgen::atlas_detail::separation(s, t) < -1e-9;
    return n;
  };
  const std::string shared = dir() + "/shared-out.gltf", apart = dir() + "/apart-out.gltf";
  const std::string rep = dir() + "/shared-report.json";
  Run r = run("cut -q " + in + " -o " + shared + " --report " + rep);
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(run("cut -q " + in + " -o " + apart + " --atlas-per-mesh").code == 0);
  CHECK(overlaps(uv_tris(shared, 0), uv_tris(shared, 2)) == 0);
  CHECK(overlaps(uv_tris(apart, 0), uv_tris(apart, 2)) > 0);  // each filled [0,1]² on its own
  // Mesh 1 has its own texture: its own atlas either way.
  const json j = json::parse(slurp_file(rep));
  REQUIRE(j["meshes"].size() == 2);
  CHECK(j["meshes"][0]["meshes"] == json::array({0, 2}));
  CHECK(j["meshes"][1]["meshes"] == json::array({1}));
  CHECK(j["meshes"][0]["metrics"]["validity"]["valid"] == true);
  CHECK(j["meshes"][0]["triangles"].get<int>() == 12 + 14);
}

TEST_CASE("glTF outputs pass Khronos' glTF-Validator", "[gltf][cli][validator]") {
  // The validator runs under node from tests/gltf/node_modules
  // (tests/gltf/install_validator.sh; npm, so not in CI) or NODE_PATH.
  const fs::path modules = fs::path(SEAMGEN_SOURCE_DIR) / "tests/gltf/node_modules";
  const char* node_path = std::getenv("NODE_PATH");
  const bool have = fs::exists(modules / "gltf-validator") ||
                    (node_path && fs::exists(fs::path(node_path) / "gltf-validator"));
  if (!have || std::system("node --version > /dev/null 2>&1") != 0) {
    std::printf("SKIPPED: glTF-Validator not installed (bash tests/gltf/install_validator.sh)\n");
    std::fflush(stdout);
    std::exit(4);
  }
  std::vector<std::string> outs;
  auto cut = [&](const std::string& name, const Builder& b, const std::string& args) {
    const std::string in = write(name + "-in.gltf", b.gltf());
    for (const char* ext : {".gltf", ".glb"}) {
      const std::string out = dir() + "/" + name + "-out" + ext;
      const Run r = run("cut -q " + in + " -o " + out + " " + args);
      INFO(name << ": " << r.err);
      REQUIRE(r.code == 0);
      outs.push_back(out);
    }
  };
  for (int it : {kUByte, kUShort, kUInt}) cut("scene" + std::to_string(it), test_scene(it), "");
  cut("uvset1", scene_with_uvs(), "--uv-set 1");
  Builder shared = test_scene(kUShort);
  for (auto& prim : shared.j["meshes"][2]["primitives"]) prim["material"] = 0;
  cut("shared", shared, "");
  std::string files;
  for (const std::string& f : outs) files += " " + f;
  const std::string log = dir() + "/validator.txt";
  const std::string env = have && fs::exists(modules / "gltf-validator") ? "NODE_PATH=" + modules.string() + " " : "";
  const int rc = std::system((env + "node " + std::string(SEAMGEN_SOURCE_DIR) + "/tests/gltf/validate.js" + files +
                              " > " + log + " 2>&1").c_str());
  const std::string report = slurp_file(log);
  std::printf("%s", report.c_str());  // warnings are reported, errors fail
  INFO(report);
  CHECK(rc == 0);
  CHECK(report.find(" 0 errors") != std::string::npos);
}
