// glTF 2.0 reading and writing (gltf_io.h) on files the tests write by hand,
// checked with an independent reader (gltf_fixture.h).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "gltf_fixture.h"
#include "round_trip.h"
#include "atlas/atlas.h"
#include "base/error.h"
#include "io/gltf_io.h"
#include "mesh/mesh.h"

namespace fs = std::filesystem;
using namespace gltf_test;
using seamgen::GltfAsset;

namespace {

const std::string& tmp() {
  static const std::string d = [] {
    std::string t = (fs::temp_directory_path() / "seamgen-gltf-XXXXXX").string();
    return std::string(mkdtemp(t.data()));
  }();
  return d;
}

std::string put(const std::string& name, const std::string& bytes) {
  const std::string p = tmp() + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// seamgen's own unwrap, minus the model: the atlas opens the closed meshes
// itself. Returns the seam edge count per mesh.
std::vector<size_t> unwrap_all(GltfAsset& asset) {
  std::vector<size_t> seams;
  for (size_t i = 0; i < asset.meshes().size(); ++i) {
    const seamgen::InputMesh& in = asset.meshes()[i].soup;
    seamgen::RepairReport rep;
    const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, &rep);
    seamgen::AtlasReport arep;
    const seamgen::Atlas atlas = seamgen::build_atlas(mesh, {}, {}, &arep);
    REQUIRE(seamgen::check_atlas(mesh, atlas).valid());
    asset.set_uvs(i, seamgen::corner_uvs_from_atlas(in, mesh, atlas.tri_uv, atlas.tri_chart));
    seams.push_back(atlas.seam_edges.size());
  }
  return seams;
}

}  // namespace

TEST_CASE("glTF: read the test scene (positions in world space, all index types)", "[gltf]") {
  for (int it : {kUByte, kUShort, kUInt}) {
    INFO("index type " << it);
    const Builder b = test_scene(it);
    for (const std::string& path : {put("scene.gltf", b.gltf()), put("scene.glb", b.glb())}) {
      INFO(path);
      const GltfAsset asset = GltfAsset::read(path);
      REQUIRE(asset.meshes().size() == 3);
      CHECK(asset.num_nodes() == 4);
      CHECK(asset.num_materials() == 2);
      const seamgen::GltfMesh& cube = asset.meshes()[0];
      CHECK(cube.name == "cube");
      CHECK(cube.node == 0);
      CHECK(cube.instances == 2);
      CHECK(cube.soup.positions.size() == 24);
      CHECK(cube.soup.num_faces() == 12);
      CHECK(cube.soup.has_uv);
      // Cube vertex 0 is (1, -1, -1); node 0 scales by (2, 1, 0.5) and moves by (1, 2, 3).
      CHECK(cube.soup.positions[0] == seamgen::Vec3{3, 1, 2.5});
      const seamgen::GltfMesh& octa = asset.meshes()[1];
      CHECK(octa.node == 1);
      CHECK(octa.soup.num_faces() == 8);
      CHECK(octa.soup.positions.size() == 24);
      CHECK_FALSE(octa.soup.has_uv);
      // Octa vertex 0 is (1, 0, 0): rotated to (0, 1, 0) by node 1, then through node 0.
      const seamgen::Vec3 p = octa.soup.positions[0];
      CHECK(p[0] == Approx(1.0).margin(1e-12));
      CHECK(p[1] == Approx(3.0));
      CHECK(p[2] == Approx(3.0));
      const seamgen::GltfMesh& strip = asset.meshes()[2];
      CHECK(strip.soup.num_faces() == 2 + 12);
      CHECK(strip.triangle_primitives == 2);
      // Strip triangles (0 1 2) and (1 3 2): both face +z.
      CHECK(std::vector<int64_t>(strip.soup.corner_vertex.begin(), strip.soup.corner_vertex.begin() + 6) ==
            std::vector<int64_t>{0, 1, 2, 1, 3, 2});
      CHECK(strip.soup.corner_vertex[6] == 4 + 0);  // the box's vertices follow the strip's
      CHECK(strip.soup.positions.size() == 4 + 8);
    }
  }
}

TEST_CASE("glTF: cut round trip keeps everything but the new UVs", "[gltf]") {
  for (int it : {kUByte, kUShort, kUInt})
    for (bool glb_in : {false, true})
      for (bool glb_out : {false, true}) {
        INFO("index type " << it << " in " << (glb_in ? "glb" : "gltf") << " out " << (glb_out ? "glb" : "gltf"));
        const Builder b = test_scene(it);
        const std::string in = glb_in ? put("in.glb", b.glb()) : put("in.gltf", b.gltf());
        GltfAsset asset = GltfAsset::read(in);
        const std::vector<size_t> seams = unwrap_all(asset);
        seamgen::GltfWriteOptions opt;
        opt.binary = glb_out;
        seamgen::GltfWriteReport rep;
        const std::string bytes = asset.write(opt, &rep);
        CHECK(rep.bytes == bytes.size());
        CHECK(rep.primitives_rewritten == 4);
        CHECK(rep.vertices_out == rep.vertices_in + rep.split_vertices);
        if (glb_out) CHECK(bytes.compare(0, 4, "glTF") == 0);
        else CHECK(bytes[0] == '{');
        const std::string out = put(glb_out ? "out.glb" : "out.gltf", bytes);
        const File fa = load(in), fb = load(out);
        check_round_trip(fa, fb, 0);
        // The closed meshes were cut. The 8-vertex box must split vertices
        // along its cuts; the planar strip needed no split.
        CHECK(seams[0] > 0);
        CHECK(seams[2] > 0);
        CHECK(count(fb, fb.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"]) >= 24);
        CHECK(count(fb, fb.j["meshes"][2]["primitives"][0]["attributes"]["POSITION"]) == 4);
        CHECK(count(fb, fb.j["meshes"][2]["primitives"][1]["attributes"]["POSITION"]) > 8);
        CHECK(rep.split_vertices > 0);
        // Non-indexed stays non-indexed; indices keep their type while it fits.
        CHECK_FALSE(fb.j["meshes"][1]["primitives"][0].contains("indices"));
        for (int p : {0, 1}) {
          const json& prim = fb.j["meshes"][p == 0 ? 0 : 2]["primitives"][p];
          CHECK(fb.j["accessors"][prim["indices"].get<int>()]["componentType"] == it);
        }
        // The output opens again in seamgen.
        const GltfAsset again = GltfAsset::read(out);
        REQUIRE(again.meshes().size() == 3);
        CHECK(again.meshes()[2].soup.num_faces() == 14);
        CHECK(again.meshes()[0].soup.num_faces() == 12);
      }
}

TEST_CASE("glTF: --uv-set 1 keeps TEXCOORD_0 and adds TEXCOORD_1", "[gltf]") {
  Builder b = test_scene(kUShort);
  // TEXCOORD_0 on every primitive, so set 1 is allowed everywhere.
  const std::vector<float> ouv(48, 0.25f), suv = {0, 0, 1, 0, 0, 1, 1, 1};
  b.j["meshes"][1]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.floats(ouv, "VEC2", 2);
  b.j["meshes"][2]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.floats(suv, "VEC2", 2);
  b.j["meshes"][2]["primitives"][1]["attributes"]["TEXCOORD_0"] = b.floats(std::vector<float>(16, 0.5f), "VEC2", 2);
  const std::string in = put("uv1.glb", b.glb());
  GltfAsset asset = GltfAsset::read(in);
  unwrap_all(asset);
  seamgen::GltfWriteOptions opt;
  opt.uv_set = 1;
  const std::string out = put("uv1-out.gltf", asset.write(opt));
  const File fa = load(in), fb = load(out);
  check_round_trip(fa, fb, 1);  // TEXCOORD_0 compared byte for byte per corner there
  for (const json& m : fb.j["meshes"])
    for (const json& p : m["primitives"]) {
      CHECK(p["attributes"].contains("TEXCOORD_0"));
      CHECK(p["attributes"].contains("TEXCOORD_1"));
    }
  // The cube's TEXCOORD_0 at its original 24 vertices: the input's bytes.
  const int a0 = fa.j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"];
  const int b0 = fb.j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"];
  for (size_t v = 0; v < 24; ++v) CHECK(element(fa, a0, v) == element(fb, b0, v));

  // Set 2 would leave a gap where only TEXCOORD_0 exists.
  opt.uv_set = 2;
  CHECK_THROWS_WITH(asset.write(opt), Catch::Contains("TEXCOORD sets") && Catch::Contains("--uv-set 1"));
  // Set 1 on a primitive without TEXCOORD_0 too.
  const Builder plain = test_scene(kUShort);
  GltfAsset p2 = GltfAsset::read(put("plain.gltf", plain.gltf()));
  unwrap_all(p2);
  opt.uv_set = 1;
  CHECK_THROWS_WITH(p2.write(opt), Catch::Contains("octa") && Catch::Contains("TEXCOORD"));
}

TEST_CASE("glTF: bad files are one clear error, never a crash", "[gltf][errors]") {
  const Builder b = test_scene(kUShort);
  const std::string glb = b.glb();
  auto err = [](const std::string& path) -> std::string {
    try {
      GltfAsset::read(path);
    } catch (const seamgen::Error& e) {
      return e.what();
    }
    return "";
  };
  // Truncated .glb, at several lengths.
  for (size_t len : {size_t(3), size_t(12), size_t(30), glb.size() / 2, glb.size() - 8}) {
    INFO(len);
    const std::string msg = err(put("trunc.glb", glb.substr(0, len)));
    CHECK(msg.find("trunc.glb") != std::string::npos);
    CHECK_FALSE(msg.empty());
    CHECK(msg.find('\n') == std::string::npos);
  }
  // A buffer URI that points nowhere: tinygltf's message surfaces.
  json j = json::parse(b.gltf());
  j["buffers"][0]["uri"] = "missing.bin";
  const std::string m1 = err(put("baduri.gltf", j.dump()));
  CHECK(m1.find("baduri.gltf") != std::string::npos);
  CHECK(m1.find("missing.bin") != std::string::npos);
  // A broken data URI.
  j["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@";
  CHECK_FALSE(err(put("baddata.gltf", j.dump())).empty());
  // An empty file, garbage, JSON that is not glTF.
  CHECK(err(put("empty.gltf", "")).find("empty file") != std::string::npos);
  CHECK_FALSE(err(put("garbage.glb", std::string("\x01\x02\x03garbage\xff", 11))).empty());
  CHECK_FALSE(err(put("notgltf.gltf", "{\"hello\": 1}")).empty());
  CHECK(err(tmp() + "/nope.gltf").find("no such file") != std::string::npos);
  // An index past the last vertex.
  {
    Builder c = test_scene(kUShort);
    const int ia = c.j["meshes"][0]["primitives"][0]["indices"];
    const int view = c.j["accessors"][ia]["bufferView"];
    const size_t off = c.j["bufferViews"][view]["byteOffset"];
    c.bin[off] = 200;  // vertex 200 of 24
    const std::string msg = err(put("badindex.gltf", c.gltf()));
    CHECK(msg.find("index 200") != std::string::npos);
    CHECK(msg.find("out of range") != std::string::npos);
  }
  // An accessor that runs past its buffer view.
  {
    Builder c = test_scene(kUShort);
    c.j["accessors"][0]["count"] = 1000;
    CHECK(err(put("longacc.gltf", c.gltf())).find("past the end") != std::string::npos);
  }
  // No POSITION.
  {
    Builder c = test_scene(kUShort);
    c.j["meshes"][2]["primitives"][0]["attributes"].erase("POSITION");
    c.j["meshes"][2]["primitives"][0]["attributes"]["NORMAL"] = 0;
    CHECK(err(put("nopos.gltf", c.gltf())).find("no POSITION") != std::string::npos);
  }
  // Draco: refused, named.
  {
    Builder c = test_scene(kUShort);
    c.j["extensionsUsed"].push_back("KHR_draco_mesh_compression");
    c.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    CHECK(err(put("draco.gltf", c.gltf())).find("KHR_draco_mesh_compression") != std::string::npos);
  }
  // A node cycle.
  {
    Builder c = test_scene(kUShort);
    c.j["nodes"][1]["children"] = {0};
    CHECK_FALSE(err(put("cycle.gltf", c.gltf())).empty());
  }
}

TEST_CASE("glTF: images and extensions on textures are carried through byte for byte", "[gltf]") {
  Builder b = test_scene(kUShort);
  // One image in a buffer view, one as a data URI, one external file that is not there.
  std::vector<uint8_t> png1 = {0x89, 'P', 'N', 'G', 1, 2, 3, 4, 5}, png2 = {0x89, 'P', 'N', 'G', 9, 8, 7};
  const int iv = b.view(png1.data(), png1.size());
  b.j["images"] = json::array({{{"bufferView", iv}, {"mimeType", "image/png"}, {"name", "in-view"}},
                               {{"uri", "data:image/png;base64," + base64_encode(png2)}},
                               {{"uri", "textures/albedo%20map.png"}}});
  b.j["textures"] = json::array({{{"source", 0}}, {{"source", 1}}, {{"source", 2}}});
  // (texCoord 0 left out: tinygltf writes no default values.)
  b.j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  b.j["materials"][1]["normalTexture"] = {{"index", 1}};
  b.j["materials"][1]["occlusionTexture"] = {{"index", 2}};
  const std::string in = put("img.glb", b.glb());
  GltfAsset asset = GltfAsset::read(in);
  unwrap_all(asset);
  const std::string out = put("img-out.gltf", asset.write({}));
  const File fa = load(in), fb = load(out);
  CHECK(fa.j["materials"] == fb.j["materials"]);
  CHECK(fa.j["textures"] == fb.j["textures"]);
  REQUIRE(fb.j["images"].size() == 3);
  const json& i0 = fb.j["images"][0];
  CHECK(i0["mimeType"] == "image/png");
  CHECK(i0["name"] == "in-view");
  const json& v = fb.j["bufferViews"][i0["bufferView"].get<int>()];
  const auto& buf = fb.buffers[v["buffer"].get<int>()];
  const size_t off = v.value("byteOffset", size_t(0));
  CHECK(std::vector<uint8_t>(buf.begin() + off, buf.begin() + off + v["byteLength"].get<size_t>()) == png1);
  CHECK(fb.j["images"][1]["uri"] == "data:image/png;base64," + base64_encode(png2));
  CHECK(fb.j["images"][2]["uri"] == "textures/albedo%20map.png");
}

TEST_CASE("glTF: faces build_mesh dropped get their twin's UVs, as in the API and OBJ", "[gltf]") {
  // corner_uvs_from_atlas (TEXCOORD of the written asset) on a cube with a
  // reversed copy of one triangle and a duplicate of another.
  seamgen::InputMesh in;
  const double xyz[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& p : xyz) in.positions.push_back({p[0], p[1], p[2]});
  const int tris[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                           {3, 7, 6}, {3, 6, 2}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
  for (const auto& t : tris) in.add_face({t[0], t[1], t[2]});
  in.add_face({4, 6, 5});  // 12: triangle 2 reversed
  in.add_face({6, 7, 4});  // 13: triangle 3 rotated
  seamgen::RepairReport rep;
  const seamgen::Mesh m = seamgen::build_mesh(in, {}, &rep);
  REQUIRE(m.num_tris() == 12);
  // Seams of a cross: the atlas cuts the cube into one or more charts.
  std::vector<int> seams;
  for (size_t e = 0; e < m.edges.size(); e += 3) seams.push_back(static_cast<int>(e));
  seamgen::AtlasReport ar;
  const seamgen::Atlas a = seamgen::build_atlas(m, seams, {}, &ar);
  size_t filled = 0;
  const std::vector<seamgen::Vec2> uv = seamgen::corner_uvs_from_atlas(in, m, a.tri_uv, a.tri_chart, &filled);
  REQUIRE(uv.size() == 3 * 14);
  CHECK(filled == 2);
  const int at12[3] = {0, 2, 1}, at13[3] = {1, 2, 0};
  for (int k = 0; k < 3; ++k) {
    CHECK(uv[3 * 12 + k] == uv[3 * 2 + at12[k]]);
    CHECK(uv[3 * 13 + k] == uv[3 * 3 + at13[k]]);
  }
}
