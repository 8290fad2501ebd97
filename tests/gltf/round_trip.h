// Round-trip checks shared by the glTF tests: what `cut` must keep, and the
// validity of the UV set it wrote (seamgen's atlas check on the file as an
// independent reader sees it).
#pragma once

#include <catch2/catch.hpp>
#include <map>
#include <set>

#include "gltf_fixture.h"
#include "atlas/atlas.h"
#include "mesh/mesh.h"

namespace gltf_test {

// The UV set `set` of every triangle primitive of `mesh` in `f` as one
// InputMesh (UVs back in seamgen's v-up convention), repaired and checked.
inline seamgen::AtlasCheck check_uv_set(const File& f, int mesh, int set) {
  seamgen::InputMesh in;
  for (const json& p : f.j["meshes"][mesh]["primitives"]) {
    const int pa = p["attributes"]["POSITION"], ua = p["attributes"]["TEXCOORD_" + std::to_string(set)];
    const size_t base = in.positions.size();
    for (size_t v = 0; v < count(f, pa); ++v) in.positions.push_back({number(f, pa, v, 0), number(f, pa, v, 1), number(f, pa, v, 2)});
    const std::vector<uint32_t> c = corners(f, p);
    for (size_t t = 0; t + 2 < c.size(); t += 3) {
      std::vector<int64_t> vs;
      std::vector<seamgen::Vec2> uv;
      for (int k = 0; k < 3; ++k) {
        vs.push_back(int64_t(base + c[t + k]));
        uv.push_back({number(f, ua, c[t + k], 0), 1.0 - number(f, ua, c[t + k], 1)});
      }
      in.add_face(vs, uv);
    }
  }
  seamgen::RepairReport rep;
  const seamgen::Mesh m = seamgen::build_mesh(in, {}, &rep);
  REQUIRE(m.has_uv);
  for (uint8_t h : m.tri_has_uv) REQUIRE(h == 1);
  return seamgen::check_atlas(m, m.tri_uv);
}

// Everything a round trip must keep: the same JSON outside meshes,
// accessors, buffers and views; per primitive the same triangles, every
// original attribute (and morph target) per corner byte for byte, except the
// UV set written; the new set valid; vertex counts growing only by splits.
inline void check_round_trip(const File& a, const File& b, int uv_set) {
  for (const char* key : {"asset", "nodes", "scenes", "scene", "materials", "extensionsUsed", "extras"}) {
    INFO(key);
    CHECK(a.j.value(key, json()) == b.j.value(key, json()));
  }
  // Animations: same JSON and the same sampler data.
  REQUIRE(a.j["animations"].size() == b.j["animations"].size());
  CHECK(a.j["animations"][0]["channels"] == b.j["animations"][0]["channels"]);
  for (const char* io : {"input", "output"}) {
    const int ia = a.j["animations"][0]["samplers"][0][io], ib = b.j["animations"][0]["samplers"][0][io];
    REQUIRE(count(a, ia) == count(b, ib));
    for (size_t i = 0; i < count(a, ia); ++i) CHECK(element(a, ia, i) == element(b, ib, i));
  }
  REQUIRE(a.j["meshes"].size() == b.j["meshes"].size());
  for (size_t m = 0; m < a.j["meshes"].size(); ++m) {
    const json& ma = a.j["meshes"][m];
    const json& mb = b.j["meshes"][m];
    CHECK(ma.value("name", "") == mb.value("name", ""));
    CHECK(ma.value("weights", json()) == mb.value("weights", json()));
    REQUIRE(ma["primitives"].size() == mb["primitives"].size());
    for (size_t p = 0; p < ma["primitives"].size(); ++p) {
      INFO("mesh " << m << " primitive " << p);
      const json& pa = ma["primitives"][p];
      const json& pb = mb["primitives"][p];
      CHECK(pa.value("material", -1) == pb.value("material", -1));
      CHECK(pb.value("mode", 4) == 4);
      const std::vector<uint32_t> ca = [&] {
        std::vector<uint32_t> c = corners(a, pa);
        if (pa.value("mode", 4) != 5) return c;
        std::vector<uint32_t> t;  // the strip as triangles
        for (size_t i = 0; i + 2 < c.size(); ++i)
          for (size_t k : {i, i + 1 + i % 2, i + 2 - i % 2}) t.push_back(c[k]);
        return t;
      }();
      const std::vector<uint32_t> cb = corners(b, pb);
      REQUIRE(ca.size() == cb.size());
      const std::string uv_name = "TEXCOORD_" + std::to_string(uv_set);
      // Every original attribute, the new set aside.
      std::set<std::string> names;
      for (const auto& [name, acc] : pa["attributes"].items()) {
        if (name == uv_name) continue;
        names.insert(name);
        REQUIRE(pb["attributes"].contains(name));
        const int xa = acc, xb = pb["attributes"][name];
        for (size_t c = 0; c < ca.size(); ++c) REQUIRE(element(a, xa, ca[c]) == element(b, xb, cb[c]));
      }
      CHECK(pb["attributes"].contains(uv_name));
      CHECK(pb["attributes"].size() == names.size() + 1);
      if (pa.contains("targets")) {
        REQUIRE(pb["targets"].size() == pa["targets"].size());
        for (size_t t = 0; t < pa["targets"].size(); ++t)
          for (const auto& [name, acc] : pa["targets"][t].items()) {
            const int xa = acc, xb = pb["targets"][t][name];
            for (size_t c = 0; c < ca.size(); ++c) REQUIRE(element(a, xa, ca[c]) == element(b, xb, cb[c]));
          }
      }
      // Vertices: the originals keep their index; copies only where a
      // vertex's corners got different UVs; all copies of a vertex differ in UV.
      const int na = pa["attributes"]["POSITION"], nb = pb["attributes"]["POSITION"];
      const int uva = pb["attributes"][uv_name];
      std::map<uint32_t, std::set<std::vector<uint8_t>>> uvs_of;
      std::set<uint32_t> out_used;
      for (size_t c = 0; c < ca.size(); ++c) {
        uvs_of[ca[c]].insert(element(b, uva, cb[c]));
        out_used.insert(cb[c]);
      }
      size_t expect = count(a, na);
      for (const auto& [v, s] : uvs_of) expect += s.size() - 1;
      CHECK(count(b, nb) == expect);
      CHECK(out_used.size() == [&] {
        size_t n = 0;
        for (const auto& [v, s] : uvs_of) n += s.size();
        return n;
      }());
      // The new UVs: every face mapped, no flip, no overlap, inside [0,1]².
      const seamgen::AtlasCheck chk = check_uv_set(b, int(m), uv_set);
      INFO(chk.first_problem);
      CHECK(chk.valid());
    }
  }
}

}  // namespace gltf_test
