// The public API through libseamgen: validation (error + message, nothing
// written), results in input ids, cancellation, the log sink and silence,
// reuse and seams-from-UVs round trips, the C API against the C++ API, and
// the per-component decoding against generate_seams over the whole mesh, and
// the file API (seamgen_io.h) against cut().
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "model/generate.h"
#include "mesh/mesh.h"
#include "seamgen/seamgen.h"
#include "seamgen/seamgen_c.h"
#include "seamgen/seamgen_io.h"
#include "seams/seams.h"

namespace api = seamgen::api;

namespace {

// A unit cube, 8 vertices, 12 counter-clockwise triangles.
const std::vector<float> kCubeXyz = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
const std::vector<uint32_t> kCubeTris = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                         3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};

struct Soup {
  std::vector<float> xyz;
  std::vector<uint32_t> tris;
  api::MeshInput input() const {
    api::MeshInput m;
    m.positions = xyz.data();
    m.vertex_count = xyz.size() / 3;
    m.indices = tris.data();
    m.triangle_count = tris.size() / 3;
    return m;
  }
  std::array<float, 3> pos(uint32_t v) const { return {xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]}; }
};

Soup cube(float dx = 0) {
  Soup s{kCubeXyz, kCubeTris};
  for (size_t i = 0; i < s.xyz.size(); i += 3) s.xyz[i] += dx;
  return s;
}

// The cube as an OBJ export holds it: every quad (triangle pair) has its own
// four vertices, 24 in all.
Soup obj_cube() {
  Soup s;
  for (int quad = 0; quad < 6; ++quad) {
    std::map<uint32_t, uint32_t> local;
    for (int t = 2 * quad; t < 2 * quad + 2; ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = kCubeTris[3 * t + k];
        auto it = local.find(v);
        if (it == local.end()) {
          it = local.emplace(v, static_cast<uint32_t>(s.xyz.size() / 3)).first;
          s.xyz.insert(s.xyz.end(), {kCubeXyz[3 * v], kCubeXyz[3 * v + 1], kCubeXyz[3 * v + 2]});
        }
        s.tris.push_back(it->second);
      }
  }
  return s;
}

// A result no call would produce: a call that fails must leave it as is.
api::CutResult sentinel() {
  api::CutResult r;
  r.chart_count = 4242;
  r.corner_uvs = {7.0};
  r.seam_edges = {9, 9};
  return r;
}
void require_untouched(const api::CutResult& r) {
  CHECK(r.chart_count == 4242);
  CHECK(r.corner_uvs == std::vector<double>{7.0});
  CHECK(r.seam_edges == std::vector<uint32_t>{9, 9});
}

api::Error cut_expect_failure(const api::MeshInput& m, const api::CutOptions& o = {}) {
  api::CutResult r = sentinel();
  const api::Error e = api::cut(m, o, &r);
  require_untouched(r);
  return e;
}

api::CutResult cut_ok(const api::MeshInput& m, const api::CutOptions& o = {}) {
  api::CutResult r;
  const api::Error e = api::cut(m, o, &r);
  INFO(e.message);
  REQUIRE(e.ok());
  return r;
}

using PosKey = std::array<float, 3>;
using EdgeKey = std::pair<PosKey, PosKey>;
EdgeKey edge_key(const Soup& s, uint32_t a, uint32_t b) {
  PosKey pa = s.pos(a), pb = s.pos(b);
  if (pb < pa) std::swap(pa, pb);
  return {pa, pb};
}

}  // namespace

TEST_CASE("one sampling temperature default, from the engine to the API", "[api]") {
  CHECK(seamgen::kDefaultTemperature == 0.1);
  CHECK(seamgen::GenerateOptions{}.temperature == seamgen::kDefaultTemperature);
  CHECK(seamgen::DecodeOptions{}.temperature == seamgen::kDefaultTemperature);
  CHECK(seamgen::api::CutOptions{}.temperature == seamgen::kDefaultTemperature);
}

TEST_CASE("status and stage strings", "[api]") {
  CHECK(std::string(api::status_string(api::Status::kCancelled)) == "cancelled");
  CHECK(std::string(api::status_string(api::Status::kInvalidMesh)) == "invalid mesh");
  CHECK(std::string(api::status_string(static_cast<api::Status>(99))) == "unknown status");
  CHECK(std::string(api::stage_string(api::Stage::kAtlas)) == "atlas");
  CHECK(std::string(seamgen_status_string(SEAMGEN_ERROR_INVALID_ARGUMENT)) == "invalid argument");
  CHECK(std::string(seamgen_version()) == api::version());
}

TEST_CASE("bad input gives a status and a message and writes nothing", "[api]") {
  const Soup c = cube();
  SECTION("position stride smaller than a position") {
    api::MeshInput m = c.input();
    m.position_stride = 8;
    const api::Error e = cut_expect_failure(m);
    CHECK(e.status == api::Status::kInvalidArgument);
    CHECK(e.message == "position stride 8 is smaller than one element (12 bytes)");
  }
  SECTION("triangle stride smaller than a triangle") {
    api::MeshInput m = c.input();
    m.triangle_stride = 4;
    const api::Error e = cut_expect_failure(m);
    CHECK(e.status == api::Status::kInvalidArgument);
    CHECK(e.message == "triangle stride 4 is smaller than one element (12 bytes)");
  }
  SECTION("stride × count overflows") {
    api::MeshInput m = c.input();
    m.position_stride = std::numeric_limits<size_t>::max() / 4;
    CHECK(cut_expect_failure(m).status == api::Status::kInvalidArgument);
  }
  SECTION("out-of-range index") {
    Soup bad = c;
    bad.tris[3 * 3 + 1] = 99;
    const api::Error e = cut_expect_failure(bad.input());
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message == "triangle 3, corner 1: vertex index 99 is out of range (8 vertices)");
  }
  SECTION("negative int32 index") {
    std::vector<int32_t> tris(kCubeTris.begin(), kCubeTris.end());
    tris[5] = -1;
    api::MeshInput m = c.input();
    m.indices = tris.data();
    m.index_type = api::IndexType::kInt32;
    const api::Error e = cut_expect_failure(m);
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message == "triangle 1, corner 2: vertex index -1 is out of range (8 vertices)");
  }
  SECTION("NaN and infinite positions") {
    Soup bad = c;
    bad.xyz[3 * 5 + 1] = std::numeric_limits<float>::quiet_NaN();
    api::Error e = cut_expect_failure(bad.input());
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message.rfind("vertex 5: position (1, nan, 1) is not finite", 0) == 0);
    bad = c;
    bad.xyz[0] = std::numeric_limits<float>::infinity();
    e = cut_expect_failure(bad.input());
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message.rfind("vertex 0:", 0) == 0);
  }
  SECTION("NaN UV") {
    std::vector<float> uv(16, 0.5f);
    uv[7] = std::numeric_limits<float>::quiet_NaN();
    api::MeshInput m = c.input();
    m.uvs = uv.data();
    m.uv_layout = api::UvLayout::kPerVertex;
    const api::Error e = cut_expect_failure(m);
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message == "uv of vertex 3 is not finite");
  }
  SECTION("null pointers, empty mesh, bad enums") {
    api::MeshInput m = c.input();
    m.positions = nullptr;
    CHECK(cut_expect_failure(m).message == "positions is null");
    m = c.input();
    m.uv_layout = api::UvLayout::kPerCorner;
    CHECK(cut_expect_failure(m).message == "uv_layout is set but uvs is null");
    m = c.input();
    m.triangle_count = 0;
    const api::Error e = cut_expect_failure(m);
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(e.message == "the mesh has no triangles");
    m = c.input();
    m.index_type = static_cast<api::IndexType>(9);
    CHECK(cut_expect_failure(m).message == "index_type 9 is not an IndexType");
    CHECK(api::cut(c.input(), {}, nullptr).status == api::Status::kInvalidArgument);
  }
  SECTION("all triangles degenerate") {
    Soup flat = c;
    flat.tris = {0, 1, 1, 2, 2, 2};
    const api::Error e = cut_expect_failure(flat.input());
    CHECK(e.status == api::Status::kInvalidMesh);
    CHECK(!e.message.empty());
  }
  SECTION("bad options") {
    api::CutOptions o;
    o.temperature = 0;
    api::Error e = cut_expect_failure(c.input(), o);
    CHECK(e.status == api::Status::kInvalidArgument);
    CHECK(e.message == "temperature must be > 0 (or use greedy decoding)");
    o = {};
    o.margin = 0.5;
    CHECK(cut_expect_failure(c.input(), o).message == "margin must be in [0, 0.2]");
    o = {};
    o.threads = -2;
    CHECK(cut_expect_failure(c.input(), o).status == api::Status::kInvalidArgument);
    o = {};
    o.seams = api::SeamSource::kInputUvs;
    CHECK(cut_expect_failure(c.input(), o).message == "seams from the input UVs, but the mesh has no UVs");
    o = {};
    o.seams = api::SeamSource::kEdges;
    o.seam_edges = {{0, 6}};  // a diagonal through the cube, no edge
    e = cut_expect_failure(c.input(), o);
    CHECK(e.status == api::Status::kInvalidArgument);
    CHECK(e.message == "seam edge 0 (0, 6) is not an edge of the mesh");
    o.seam_edges = {{0, 1}, {0, 8}};
    CHECK(cut_expect_failure(c.input(), o).message == "seam edge 1: vertex 8 is out of range (8 vertices)");
  }
  SECTION("weights files") {
    std::unique_ptr<api::Engine> eng;
    api::EngineOptions eo;
    eo.weights_path = "/nonexistent/model.sgw";
    api::Error e = api::Engine::create(eo, &eng);
    CHECK(e.status == api::Status::kIo);
    CHECK(e.message.find("/nonexistent/model.sgw") != std::string::npos);
    CHECK(!eng);
    const std::string junk = std::filesystem::temp_directory_path() / "seamgen_api_junk.sgw";
    std::ofstream(junk) << "this is not a weights file, just text long enough to have a header...";
    eo.weights_path = junk;
    e = api::Engine::create(eo, &eng);
    CHECK(e.status == api::Status::kFormat);
    CHECK(!eng);
    std::filesystem::remove(junk);
  }
}

TEST_CASE("a cube cut with the embedded model is valid with every input corner mapped", "[api]") {
  const Soup c = cube();
  api::CutOptions o;
  o.seed = 3;
  const api::CutResult r = cut_ok(c.input(), o);
  CHECK(r.vertex_count == 8);
  CHECK(r.triangle_count == 12);
  REQUIRE(r.corner_uvs.size() == 72);
  REQUIRE(r.triangle_chart.size() == 12);
  REQUIRE(r.corner_edge_seam.size() == 36);
  CHECK(r.metrics.valid);
  CHECK(r.metrics.charts == r.chart_count);
  CHECK(r.components == 1);
  CHECK(r.chart_count >= 1);
  // A closed cube needs cuts to flatten.
  CHECK(r.seam_edge_count() >= 1);
  for (double u : r.corner_uvs) {
    CHECK(u >= 0.0);
    CHECK(u <= 1.0);
  }
  for (int32_t ch : r.triangle_chart) {
    CHECK(ch >= 0);
    CHECK(ch < r.chart_count);
  }
  for (size_t i = 0; i < r.seam_edges.size(); i += 2) {
    CHECK(r.seam_edges[i] < r.seam_edges[i + 1]);
    CHECK(r.seam_edges[i + 1] < 8);
  }
  CHECK(r.seconds > 0);
}

TEST_CASE("EngineOptions::bf16_encoder: bf16 by default, f32 on request, named in the summary, valid atlases",
          "[api]") {
  CHECK(api::EngineOptions{}.bf16_encoder);
  std::unique_ptr<api::Engine> f32, bf16;
  REQUIRE(api::Engine::create({}, &bf16).ok());
  api::EngineOptions eo;
  eo.bf16_encoder = false;
  REQUIRE(api::Engine::create(eo, &f32).ok());
  CHECK(f32->model_summary().find("encoder=bf16") == std::string::npos);
  CHECK(bf16->model_summary().find("encoder=bf16") != std::string::npos);
  // A default engine made after the f32 one is bf16 again (each encoder math
  // has its own shared copy of the embedded model).
  std::unique_ptr<api::Engine> again;
  REQUIRE(api::Engine::create({}, &again).ok());
  CHECK(again->model_summary() == bf16->model_summary());
  const Soup c = cube();
  api::CutOptions o;
  o.seed = 3;
  for (const api::Engine* e : {bf16.get(), f32.get()}) {
    api::CutResult r;
    REQUIRE(e->cut(c.input(), o, &r).ok());
    CHECK(r.metrics.valid);
    CHECK(r.corner_uvs.size() == 72);
    CHECK(r.chart_count >= 1);
  }
}

TEST_CASE("OBJ-style cube (vertices duplicated per quad): seams and UVs per input corner", "[api]") {
  const Soup s = obj_cube();
  REQUIRE(s.xyz.size() == 24 * 3);
  api::CutOptions o;
  o.seed = 5;
  const api::CutResult r = cut_ok(s.input(), o);
  CHECK(r.repairs.welded_vertices == 16);
  CHECK(r.repairs.triangles == 12);
  CHECK(r.components == 1);  // welded into one closed cube, not six quads
  REQUIRE(r.corner_uvs.size() == 72);
  REQUIRE(r.corner_edge_seam.size() == 36);
  CHECK(r.metrics.valid);

  // Seam edges name the lowest input id at each position.
  std::map<PosKey, uint32_t> lowest;
  for (uint32_t v = 0; v < 24; ++v) lowest.emplace(s.pos(v), v);
  std::set<EdgeKey> seam_pos;
  for (size_t i = 0; i < r.seam_edges.size(); i += 2) {
    const uint32_t a = r.seam_edges[i], b = r.seam_edges[i + 1];
    CHECK(lowest.at(s.pos(a)) == a);
    CHECK(lowest.at(s.pos(b)) == b);
    seam_pos.insert(edge_key(s, a, b));
  }
  REQUIRE(!seam_pos.empty());

  // Every edge is shared by two input triangles (by position). Across a
  // seam both sides flag it and the UVs disagree; elsewhere neither flags it
  // and both endpoints have the same UV on both sides.
  struct Side {
    uint32_t t;
    int k;
  };
  std::map<EdgeKey, std::vector<Side>> sides;
  for (uint32_t t = 0; t < 12; ++t)
    for (int k = 0; k < 3; ++k) sides[edge_key(s, s.tris[3 * t + k], s.tris[3 * t + (k + 1) % 3])].push_back({t, k});
  REQUIRE(sides.size() == 18);
  auto uv_at = [&](uint32_t t, const PosKey& p) {
    for (int k = 0; k < 3; ++k)
      if (s.pos(s.tris[3 * t + k]) == p) return std::array<double, 2>{r.corner_uvs[6 * t + 2 * k], r.corner_uvs[6 * t + 2 * k + 1]};
    FAIL("position not in triangle");
    return std::array<double, 2>{};
  };
  int seams_seen = 0;
  for (const auto& [key, sd] : sides) {
    REQUIRE(sd.size() == 2);
    const bool seam = seam_pos.count(key) > 0;
    seams_seen += seam;
    CHECK(r.corner_edge_seam[3 * sd[0].t + sd[0].k] == (seam ? 1 : 0));
    CHECK(r.corner_edge_seam[3 * sd[1].t + sd[1].k] == (seam ? 1 : 0));
    const bool same = uv_at(sd[0].t, key.first) == uv_at(sd[1].t, key.first) &&
                      uv_at(sd[0].t, key.second) == uv_at(sd[1].t, key.second);
    CHECK(same == !seam);
    if (!seam) CHECK(r.triangle_chart[sd[0].t] == r.triangle_chart[sd[1].t]);
  }
  CHECK(seams_seen == static_cast<int>(r.seam_edge_count()));
}

TEST_CASE("given seam edges in any copy's ids come back as the lowest ids", "[api]") {
  const Soup s = obj_cube();
  // Name the cube's edges by the ids of the last quad that holds each corner.
  std::map<PosKey, uint32_t> highest, lowest;
  for (uint32_t v = 0; v < 24; ++v) {
    highest[s.pos(v)] = v;
    lowest.emplace(s.pos(v), v);
  }
  auto hi = [&](uint32_t cube_v) { return highest.at({kCubeXyz[3 * cube_v], kCubeXyz[3 * cube_v + 1], kCubeXyz[3 * cube_v + 2]}); };
  auto lo = [&](uint32_t cube_v) { return lowest.at({kCubeXyz[3 * cube_v], kCubeXyz[3 * cube_v + 1], kCubeXyz[3 * cube_v + 2]}); };
  // The ring around the top face plus one vertical edge: a lid and a tube opened along one side.
  const std::vector<std::array<uint32_t, 2>> cube_edges = {{4, 5}, {5, 6}, {6, 7}, {4, 7}, {0, 4}};
  api::CutOptions o;
  o.seams = api::SeamSource::kEdges;
  for (const auto& e : cube_edges) o.seam_edges.push_back({hi(e[0]), hi(e[1])});
  const api::CutResult r = cut_ok(s.input(), o);
  std::set<std::pair<uint32_t, uint32_t>> want, got;
  for (const auto& e : cube_edges) {
    const uint32_t a = lo(e[0]), b = lo(e[1]);
    want.insert({std::min(a, b), std::max(a, b)});
  }
  for (size_t i = 0; i < r.source_seam_edges.size(); i += 2) got.insert({r.source_seam_edges[i], r.source_seam_edges[i + 1]});
  CHECK(got == want);
  CHECK(r.metrics.valid);
  // Every given seam that opens is a final seam.
  std::set<std::pair<uint32_t, uint32_t>> fin;
  for (size_t i = 0; i < r.seam_edges.size(); i += 2) fin.insert({r.seam_edges[i], r.seam_edges[i + 1]});
  for (const auto& e : want) CHECK(fin.count(e) == 1);
}

TEST_CASE("strided interleaved double positions and uint16 indices give the packed result", "[api]") {
  const Soup c = cube();
  struct Vtx {
    double pos[3];
    float colour[3];
  };
  std::vector<Vtx> verts(8);
  for (int v = 0; v < 8; ++v)
    for (int i = 0; i < 3; ++i) verts[v].pos[i] = c.xyz[3 * v + i], verts[v].colour[i] = 0.25f;
  std::vector<uint16_t> tris;  // 4 per triangle: the 4th is padding
  for (size_t t = 0; t < 12; ++t) tris.insert(tris.end(), {uint16_t(c.tris[3 * t]), uint16_t(c.tris[3 * t + 1]), uint16_t(c.tris[3 * t + 2]), 0xFFFF});
  api::MeshInput m;
  m.positions = verts.data();
  m.position_type = api::RealType::kFloat64;
  m.position_stride = sizeof(Vtx);
  m.vertex_count = 8;
  m.indices = tris.data();
  m.index_type = api::IndexType::kUInt16;
  m.triangle_stride = 8;
  m.triangle_count = 12;
  api::CutOptions o;
  o.seed = 11;
  const api::CutResult a = cut_ok(c.input(), o), b = cut_ok(m, o);
  CHECK(a.corner_uvs == b.corner_uvs);
  CHECK(a.seam_edges == b.seam_edges);
  CHECK(a.triangle_chart == b.triangle_chart);
}

TEST_CASE("dropped triangles keep their ids and get UVs", "[api]") {
  Soup s = cube();
  s.tris.insert(s.tris.end(), {4, 5, 6});  // 12: duplicate of triangle 2
  s.tris.insert(s.tris.end(), {0, 0, 1});  // 13: degenerate
  const api::CutResult r = cut_ok(s.input());
  CHECK(r.triangle_count == 14);
  CHECK(r.repairs.duplicate_triangles == 1);
  CHECK(r.repairs.degenerate_triangles == 1);
  REQUIRE(r.corner_uvs.size() == 6 * 14);
  CHECK(r.metrics.valid);
  // The duplicate takes the UVs of its original.
  for (int i = 0; i < 6; ++i) CHECK(r.corner_uvs[6 * 12 + i] == r.corner_uvs[6 * 2 + i]);
  CHECK(r.triangle_chart[12] == r.triangle_chart[2]);
  CHECK(r.triangle_chart[13] >= 0);
  for (int k = 0; k < 3; ++k) CHECK(r.corner_edge_seam[3 * 13 + k] == 0);
}

TEST_CASE("a reversed or rotated copy of a triangle takes its original's chart and UVs, vertex by vertex", "[api]") {
  Soup s = cube();
  s.tris.insert(s.tris.end(), {4, 6, 5});  // 12: triangle 2 (4 5 6) reversed
  s.tris.insert(s.tris.end(), {6, 7, 4});  // 13: triangle 3 (4 6 7) rotated
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    INFO("seed " << seed);
    api::CutOptions o;
    o.seed = seed;
    const api::CutResult r = cut_ok(s.input(), o);
    CHECK(r.repairs.double_sided_triangles == 1);
    CHECK(r.repairs.duplicate_triangles == 1);
    REQUIRE(r.corner_uvs.size() == 6 * 14);
    CHECK(r.metrics.valid);
    auto uv = [&](int t, int k, int c) { return r.corner_uvs[6 * t + 2 * k + c]; };
    // corner k of the copy sits on the original's corner at[k]
    const int at12[3] = {0, 2, 1}, at13[3] = {1, 2, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        CHECK(uv(12, k, c) == uv(2, at12[k], c));
        CHECK(uv(13, k, c) == uv(3, at13[k], c));
      }
    CHECK(r.triangle_chart[12] == r.triangle_chart[2]);
    CHECK(r.triangle_chart[13] == r.triangle_chart[3]);
  }
}

TEST_CASE("UV round trips: reuse a valid atlas or read seams from UVs", "[api]") {
  const Soup c = cube();
  api::CutOptions o;
  o.seed = 2;
  const api::CutResult first = cut_ok(c.input(), o);
  api::MeshInput m = c.input();
  m.uvs = first.corner_uvs.data();
  m.uv_type = api::RealType::kFloat64;
  m.uv_layout = api::UvLayout::kPerCorner;

  SECTION("reuse_valid_uvs keeps them exactly") {
    api::CutOptions ro;
    ro.reuse_valid_uvs = true;
    const api::CutResult r = cut_ok(m, ro);
    CHECK(r.reused_input_uvs);
    CHECK(r.corner_uvs == first.corner_uvs);
    CHECK(r.chart_count == first.chart_count);
    CHECK(r.seam_edges == first.seam_edges);
    CHECK(r.corner_edge_seam == first.corner_edge_seam);
    CHECK(r.metrics.valid);
  }
  SECTION("invalid UVs are not reused") {
    std::vector<double> zeros(72, 0.0);
    m.uvs = zeros.data();
    api::CutOptions ro;
    ro.reuse_valid_uvs = true;
    const api::CutResult r = cut_ok(m, ro);
    CHECK(!r.reused_input_uvs);
    CHECK(r.metrics.valid);
  }
  SECTION("seams from the UVs are the first cut's seams") {
    api::CutOptions uo;
    uo.seams = api::SeamSource::kInputUvs;
    const api::CutResult r = cut_ok(m, uo);
    CHECK(!r.reused_input_uvs);
    CHECK(r.source_seam_edges == first.seam_edges);
    CHECK(r.metrics.valid);
  }
}

TEST_CASE("progress: stages in order and percent never decreasing up to done at 100", "[api]") {
  const Soup a = cube(), b = cube(3);  // two components
  Soup two = a;
  for (float x : b.xyz) two.xyz.push_back(x);
  for (uint32_t v : b.tris) two.tris.push_back(v + 8);
  std::vector<std::pair<api::Stage, double>> calls;
  api::CutOptions o;
  o.threads = 2;
  o.progress = [&](api::Stage s, double p) {
    calls.push_back({s, p});
    return true;
  };
  const api::CutResult r = cut_ok(two.input(), o);
  CHECK(r.components == 2);
  REQUIRE(calls.size() >= 6);
  for (size_t i = 1; i < calls.size(); ++i) {
    CHECK(static_cast<int>(calls[i].first) >= static_cast<int>(calls[i - 1].first));
    CHECK(calls[i].second >= calls[i - 1].second);
  }
  CHECK(calls.front().first == api::Stage::kPrepare);
  CHECK(calls.back().first == api::Stage::kDone);
  CHECK(calls.back().second == 100.0);
  CHECK(std::count_if(calls.begin(), calls.end(), [](const auto& c) { return c.first == api::Stage::kSeams; }) >= 3);
}

TEST_CASE("cancelling from the progress callback returns kCancelled", "[api]") {
  const Soup c = cube();
  for (api::Stage at : {api::Stage::kPrepare, api::Stage::kSeams, api::Stage::kAtlas}) {
    api::CutOptions o;
    int after = 0;
    o.progress = [&](api::Stage s, double) {
      if (s == at) return false;
      if (static_cast<int>(s) > static_cast<int>(at)) ++after;
      return true;
    };
    api::CutResult r = sentinel();
    const api::Error e = api::cut(c.input(), o, &r);
    INFO("stage " << api::stage_string(at));
    CHECK(e.status == api::Status::kCancelled);
    CHECK(e.message == std::string("cancelled by the progress callback (stage ") + api::stage_string(at) + ")");
    CHECK(after == 0);  // no later stage started
    require_untouched(r);
  }
  SECTION("cancelled from a worker thread while parts decode in parallel") {
    Soup four = c;
    for (int k = 1; k < 4; ++k) {
      const Soup b = cube(3 * k);
      const uint32_t base = static_cast<uint32_t>(four.xyz.size() / 3);
      for (float x : b.xyz) four.xyz.push_back(x);
      for (uint32_t v : b.tris) four.tris.push_back(v + base);
    }
    api::CutOptions o;
    o.threads = 2;
    std::atomic<int> seams_calls{0};
    o.progress = [&](api::Stage s, double) { return s != api::Stage::kSeams || ++seams_calls < 2; };
    api::CutResult r = sentinel();
    const api::Error e = api::cut(four.input(), o, &r);
    CHECK(e.status == api::Status::kCancelled);
    require_untouched(r);
  }
  SECTION("a throwing callback cancels too") {
    api::CutOptions o;
    o.progress = [](api::Stage, double) -> bool { throw std::runtime_error("pipeline shut down"); };
    api::CutResult r = sentinel();
    CHECK(api::cut(c.input(), o, &r).status == api::Status::kCancelled);
    require_untouched(r);
  }
}

namespace {

// Everything written to fd 1 and 2 while f runs.
template <class F>
std::string captured_output(F&& f) {
  std::fflush(stdout);
  std::fflush(stderr);
  const std::string path = std::filesystem::temp_directory_path() / ("seamgen_api_out_" + std::to_string(getpid()));
  const int fd = ::open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0600);
  REQUIRE(fd >= 0);
  const int saved1 = ::dup(1), saved2 = ::dup(2);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  f();
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(saved1, 1);
  ::dup2(saved2, 2);
  ::close(saved1);
  ::close(saved2);
  ::close(fd);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return text;
}

}  // namespace

TEST_CASE("the log sink gets the messages and nothing reaches stdout or stderr", "[api]") {
  Soup s = obj_cube();
  s.tris.insert(s.tris.end(), {0, 0, 1});  // a degenerate triangle to report
  std::vector<std::pair<api::LogLevel, std::string>> lines;
  api::CutOptions o;
  o.threads = 2;
  o.log = [&](api::LogLevel l, std::string_view m) { lines.push_back({l, std::string(m)}); };
  api::Error e, quiet_e, bad_e;
  const std::string out = captured_output([&] {
    api::CutResult r;
    e = api::cut(s.input(), o, &r);
    api::CutOptions quiet;  // no sink: dropped, still silent
    quiet_e = api::cut(s.input(), quiet, &r);
    Soup bad = s;
    bad.tris[0] = 1000;
    bad_e = api::cut(bad.input(), o, &r);
  });
  CHECK(out.empty());
  CHECK(e.ok());
  CHECK(quiet_e.ok());
  CHECK(bad_e.status == api::Status::kInvalidMesh);
  REQUIRE(!lines.empty());
  auto has = [&](const std::string& needle) {
    return std::any_of(lines.begin(), lines.end(), [&](const auto& l) { return l.second.find(needle) != std::string::npos; });
  };
  CHECK(has("repairs: "));
  CHECK(has("1 degenerate faces dropped"));
  CHECK(has(" seam edges from the model (1 parts)"));
  CHECK(has("atlas: "));
  for (const auto& [level, text] : lines) {
    CHECK(!text.empty());
    CHECK(text.back() != '\n');
  }
}

// The soup as the C API's mesh (packed float positions, uint32 indices).
seamgen_mesh c_mesh(const Soup& s) {
  seamgen_mesh m;
  seamgen_mesh_init(&m);
  m.positions = s.xyz.data();
  m.vertex_count = s.xyz.size() / 3;
  m.indices = s.tris.data();
  m.triangle_count = s.tris.size() / 3;
  return m;
}

// A cube [-1,1]^3 with every side an n x n grid of quads (each side its own
// vertices; the engine welds the shared edges): 12 n^2 triangles.
Soup grid_cube(int n) {
  Soup s;
  for (int a = 0; a < 3; ++a)
    for (int sign : {-1, 1}) {
      int u = (a + 1) % 3, v = (a + 2) % 3;
      if (sign < 0) std::swap(u, v);  // u x v points outward
      const uint32_t base = static_cast<uint32_t>(s.xyz.size() / 3);
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          float p[3];
          p[a] = static_cast<float>(sign);
          p[u] = -1.f + 2.f * i / n;
          p[v] = -1.f + 2.f * j / n;
          s.xyz.insert(s.xyz.end(), {p[0], p[1], p[2]});
        }
      auto id = [&](int i, int j) { return base + static_cast<uint32_t>(j * (n + 1) + i); };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          s.tris.insert(s.tris.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

TEST_CASE("the C API's max_patch_tris and engine options reach the engine", "[api][c]") {
  const Soup s = grid_cube(6);  // 432 triangles
  api::CutOptions o;
  o.seed = 2;
  o.threads = 1;
  o.max_patch_tris = 60;
  const api::CutResult divided = cut_ok(s.input(), o);
  o.max_patch_tris = 0;
  const api::CutResult whole = cut_ok(s.input(), o);
  REQUIRE(divided.source_seam_edges != whole.source_seam_edges);  // the option matters on this mesh

  seamgen_engine_options eo;
  seamgen_engine_options_init(&eo);
  CHECK(eo.weights_path == nullptr);
  CHECK(eo.bf16_encoder == 1);
  seamgen_engine* eng = nullptr;
  REQUIRE(seamgen_engine_create_with(&eo, &eng) == SEAMGEN_OK);
  std::unique_ptr<api::Engine> cpp_default;
  REQUIRE(api::Engine::create({}, &cpp_default).ok());
  CHECK(std::string(seamgen_engine_summary(eng)) == cpp_default->model_summary());
  seamgen_mesh m = c_mesh(s);
  seamgen_options co;
  seamgen_options_init(&co);
  CHECK(co.max_patch_tris == api::CutOptions{}.max_patch_tris);
  CHECK(co.candidates == api::CutOptions{}.candidates);
  co.seed = 2;
  co.threads = 1;
  auto source_seams = [&](int max_patch_tris) {
    co.max_patch_tris = max_patch_tris;
    seamgen_result* r = nullptr;
    REQUIRE(seamgen_cut(eng, &m, &co, &r) == SEAMGEN_OK);
    size_t n = 0;
    const uint32_t* e = seamgen_result_source_seam_edges(r, &n);
    std::vector<uint32_t> out(e, e + 2 * n);
    seamgen_result_destroy(r);
    return out;
  };
  CHECK(source_seams(60) == divided.source_seam_edges);
  CHECK(source_seams(0) == whole.source_seam_edges);
  co.max_patch_tris = -1;
  seamgen_result* none = nullptr;
  CHECK(seamgen_cut(eng, &m, &co, &none) == SEAMGEN_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(seamgen_last_error()).find("max_patch_tris") != std::string::npos);
  seamgen_engine_destroy(eng);

  eo.bf16_encoder = 0;
  REQUIRE(seamgen_engine_create_with(&eo, &eng) == SEAMGEN_OK);
  api::EngineOptions ceo;
  ceo.bf16_encoder = false;
  std::unique_ptr<api::Engine> cpp_f32;
  REQUIRE(api::Engine::create(ceo, &cpp_f32).ok());
  CHECK(std::string(seamgen_engine_summary(eng)) == cpp_f32->model_summary());
  CHECK(std::string(seamgen_engine_summary(eng)).find("encoder=bf16") == std::string::npos);
  api::CutResult cpp_r;
  o.max_patch_tris = 60;
  REQUIRE(cpp_f32->cut(s.input(), o, &cpp_r).ok());
  CHECK(source_seams(60) == cpp_r.source_seam_edges);
  seamgen_engine_destroy(eng);

  eo.bf16_encoder = 0;
  eo.weights_path = "/nonexistent.sgw";
  seamgen_engine* e2 = nullptr;
  CHECK(seamgen_engine_create_with(&eo, &e2) == SEAMGEN_ERROR_IO);
  CHECK(e2 == nullptr);
  CHECK(seamgen_engine_create_with(nullptr, &e2) == SEAMGEN_OK);  // NULL options = defaults
  CHECK(std::string(seamgen_engine_summary(e2)) == cpp_default->model_summary());
  seamgen_engine_destroy(e2);
  CHECK(std::string(seamgen_engine_summary(nullptr)).empty());
}

TEST_CASE("per-component decoding equals generate_seams over the whole mesh whatever the threads", "[api]") {
  // Three parts: two cubes and an OBJ-style cube further out.
  Soup all;
  auto add = [&](const Soup& p, float dx) {
    const uint32_t base = static_cast<uint32_t>(all.xyz.size() / 3);
    for (size_t i = 0; i < p.xyz.size(); ++i) all.xyz.push_back(p.xyz[i] + (i % 3 == 0 ? dx : 0.f));
    for (uint32_t v : p.tris) all.tris.push_back(v + base);
  };
  add(cube(), 0);
  add(cube(), 2.5f);
  add(obj_cube(), 5.0f);
  api::CutOptions o;
  o.seed = 9;
  o.threads = 1;
  const api::CutResult serial = cut_ok(all.input(), o);
  o.threads = 2;
  const api::CutResult parallel = cut_ok(all.input(), o);
  CHECK(serial.components == 3);
  CHECK(serial.source_seam_edges == parallel.source_seam_edges);
  CHECK(serial.corner_uvs == parallel.corner_uvs);

  // The engine, directly.
  seamgen::InputMesh in;
  for (size_t v = 0; v < all.xyz.size(); v += 3) in.positions.push_back({all.xyz[v], all.xyz[v + 1], all.xyz[v + 2]});
  for (size_t t = 0; t < all.tris.size(); t += 3) in.add_face({all.tris[t], all.tris[t + 1], all.tris[t + 2]});
  seamgen::RepairReport rep;
  const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, &rep);
  seamgen::GenerateOptions go;
  go.seed = 9;
  const std::vector<int> edges = seamgen::chain_edges(mesh, seamgen::model_seams(mesh, "", go));
  std::set<std::pair<uint32_t, uint32_t>> want;
  for (int e : edges) {
    const uint32_t a = mesh.vertex_input[mesh.edges[e][0]], b = mesh.vertex_input[mesh.edges[e][1]];
    want.insert({std::min(a, b), std::max(a, b)});
  }
  std::vector<uint32_t> want_flat;
  for (const auto& [a, b] : want) want_flat.insert(want_flat.end(), {a, b});
  CHECK(serial.source_seam_edges == want_flat);
}

TEST_CASE("the C API agrees with the C++ API", "[api][c]") {
  const Soup s = obj_cube();
  api::CutOptions o;
  o.seed = 4;
  const api::CutResult cpp = cut_ok(s.input(), o);

  seamgen_engine* eng = nullptr;
  REQUIRE(seamgen_engine_create(nullptr, &eng) == SEAMGEN_OK);
  seamgen_mesh m = c_mesh(s);
  seamgen_options co;
  seamgen_options_init(&co);
  // The defaults are the C++ defaults.
  const api::CutOptions d;
  CHECK(co.temperature == d.temperature);
  CHECK(co.margin == d.margin);
  CHECK(co.weld_tolerance == d.weld_tolerance);
  CHECK(co.flatten_iterations == d.flatten_iterations);
  CHECK(co.pack_splits == d.pack_splits);
  CHECK(co.merge_tiny == d.merge_tiny);
  CHECK(co.merge_tiny == 1);
  CHECK(co.straighten_strips == 1);
  CHECK(d.straighten_strips);
  CHECK(co.max_stretch == d.max_stretch);
  CHECK(co.keep_holes == 1);
  CHECK(co.compute_metrics == 1);
  co.seed = 4;
  int log_lines = 0;
  co.log = [](void* user, seamgen_log_level, const char* msg) {
    if (std::strlen(msg) > 0) ++*static_cast<int*>(user);
  };
  co.log_user = &log_lines;
  seamgen_result* r = nullptr;
  REQUIRE(seamgen_cut(eng, &m, &co, &r) == SEAMGEN_OK);
  REQUIRE(r);
  CHECK(log_lines > 0);
  const size_t nt = seamgen_result_triangle_count(r);
  REQUIRE(nt == 12);
  CHECK(std::vector<double>(seamgen_result_corner_uvs(r), seamgen_result_corner_uvs(r) + 6 * nt) == cpp.corner_uvs);
  CHECK(std::vector<int32_t>(seamgen_result_triangle_charts(r), seamgen_result_triangle_charts(r) + nt) == cpp.triangle_chart);
  CHECK(seamgen_result_chart_count(r) == cpp.chart_count);
  size_t n = 0;
  const uint32_t* se = seamgen_result_seam_edges(r, &n);
  CHECK(std::vector<uint32_t>(se, se + 2 * n) == cpp.seam_edges);
  const uint32_t* ss = seamgen_result_source_seam_edges(r, &n);
  CHECK(std::vector<uint32_t>(ss, ss + 2 * n) == cpp.source_seam_edges);
  CHECK(std::vector<uint8_t>(seamgen_result_corner_edge_seams(r), seamgen_result_corner_edge_seams(r) + 3 * nt) == cpp.corner_edge_seam);
  seamgen_metrics mt;
  seamgen_result_metrics(r, &mt);
  CHECK(mt.valid == 1);
  CHECK(mt.charts == cpp.metrics.charts);
  CHECK(mt.distortion == cpp.metrics.distortion);
  CHECK(seamgen_result_reused_input_uvs(r) == 0);
  seamgen_repairs rp;
  seamgen_result_repairs(r, &rp);
  CHECK(rp.welded_vertices == 16);
  CHECK(rp.welded_vertices == cpp.repairs.welded_vertices);
  CHECK(rp.triangles == 12);
  CHECK(seamgen_result_components(r) == 1);
  CHECK(seamgen_result_added_edges(r) == cpp.added_edges);
  CHECK(seamgen_result_seconds(r) > 0);
  seamgen_result_destroy(r);

  SECTION("errors: same status and message, nothing returned") {
    Soup bad = s;
    bad.tris[7] = 24;
    m.indices = bad.tris.data();
    seamgen_result* none = nullptr;
    CHECK(seamgen_cut(eng, &m, &co, &none) == SEAMGEN_ERROR_INVALID_MESH);
    CHECK(none == nullptr);
    api::CutResult ignored;
    CHECK(std::string(seamgen_last_error()) == api::cut(bad.input(), {}, &ignored).message);
    CHECK(std::string(seamgen_last_error()) == "triangle 2, corner 1: vertex index 24 is out of range (24 vertices)");
    CHECK(seamgen_cut(nullptr, &m, &co, &none) == SEAMGEN_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(seamgen_last_error()) == "engine is NULL");
    seamgen_engine* e2 = nullptr;
    CHECK(seamgen_engine_create("/nonexistent.sgw", &e2) == SEAMGEN_ERROR_IO);
    CHECK(e2 == nullptr);
  }
  SECTION("cancel from a C callback") {
    co.progress = [](void*, seamgen_stage stage, double) { return stage == SEAMGEN_STAGE_SEAMS ? 0 : 1; };
    seamgen_result* none = nullptr;
    CHECK(seamgen_cut(eng, &m, &co, &none) == SEAMGEN_ERROR_CANCELLED);
    CHECK(none == nullptr);
    CHECK(std::string(seamgen_last_error()) == "cancelled by the progress callback (stage seams)");
  }
  SECTION("given seam edges through the C options") {
    const uint32_t edges[] = {0, 1};
    co.seams = SEAMGEN_SEAMS_EDGES;
    co.seam_edges = edges;
    co.seam_edge_count = 1;
    seamgen_result* g = nullptr;
    REQUIRE(seamgen_cut(eng, &m, &co, &g) == SEAMGEN_OK);
    size_t k = 0;
    const uint32_t* src = seamgen_result_source_seam_edges(g, &k);
    REQUIRE(k == 1);
    CHECK(src[0] == 0);
    CHECK(src[1] == 1);
    seamgen_result_destroy(g);
  }
  seamgen_engine_destroy(eng);
  seamgen_engine_destroy(nullptr);
  seamgen_result_destroy(nullptr);
}

TEST_CASE("one Engine serves cut() from several threads at once", "[api]") {
  std::unique_ptr<api::Engine> eng;
  REQUIRE(api::Engine::create({}, &eng).ok());
  REQUIRE(eng);
  CHECK(eng->model_summary().rfind("embedded: ", 0) == 0);
  const Soup s = obj_cube();
  api::CutOptions o;
  o.seed = 6;
  o.threads = 1;
  api::CutResult ref;
  REQUIRE(eng->cut(s.input(), o, &ref).ok());
  std::vector<api::CutResult> res(4);
  std::vector<api::Error> err(4);
  std::vector<std::thread> workers;
  for (int i = 0; i < 4; ++i) workers.emplace_back([&, i] { err[i] = eng->cut(s.input(), o, &res[i]); });
  for (std::thread& t : workers) t.join();
  for (int i = 0; i < 4; ++i) {
    CHECK(err[i].ok());
    CHECK(res[i].corner_uvs == ref.corner_uvs);
    CHECK(res[i].seam_edges == ref.seam_edges);
  }
}

TEST_CASE("the file API: a mesh file cut as a file agrees with cut() on its triangles", "[api][io]") {
  const std::string path = std::string(SEAMGEN_SOURCE_DIR) + "/apps/examples/capsule.obj";
  api::MeshFile file;
  REQUIRE(api::load_mesh_file(path, &file).ok());
  REQUIRE(file.face_count() == 600);  // all triangles: the file's faces are its triangles
  REQUIRE(file.triangles.size() == 3 * file.face_count());
  CHECK(file.has_uvs);
  std::unique_ptr<api::Engine> engine;
  REQUIRE(api::Engine::create({}, &engine).ok());
  api::FileCutOptions fo;
  fo.cut.threads = 1;
  std::unique_ptr<api::FileCut> cut;
  REQUIRE(api::FileCut::run(engine.get(), file, fo, &cut).ok());
  api::CutResult r;
  REQUIRE(engine->cut(file.input(), fo.cut, &r).ok());
  const api::FileCutSummary& s = cut->summary();
  CHECK(s.seams_from == "model");
  CHECK(s.charts == r.chart_count);
  CHECK(s.added_edges == r.added_edges);
  CHECK(s.distortion == r.metrics.distortion);
  CHECK(s.valid == r.metrics.valid);
  CHECK(s.validity.rfind("valid", 0) == 0);

  std::string obj, seams, parts, report, png;
  REQUIRE(cut->obj(&obj).ok());
  CHECK(obj.find("\nvt ") != std::string::npos);
  REQUIRE(cut->seams_json(&seams).ok());
  CHECK(seams.find("\"seams_from\":\"model\"") != std::string::npos);
  REQUIRE(cut->parts_json(&parts).ok());
  CHECK(parts.find("\"face_part\"") != std::string::npos);
  REQUIRE(cut->report_json("out.obj", &report).ok());
  CHECK(report.find("\"output\": \"out.obj\"") != std::string::npos);
  REQUIRE(cut->preview_png(&png).ok());
  CHECK(png.compare(1, 3, "PNG") == 0);

  // The model needs an engine; a missing file is kIo naming it.
  std::unique_ptr<api::FileCut> none;
  CHECK(api::FileCut::run(nullptr, file, fo, &none).status == api::Status::kInvalidArgument);
  CHECK(!none);
  api::MeshFile missing;
  const api::Error e = api::load_mesh_file(path + ".missing.obj", &missing);
  CHECK(e.status == api::Status::kIo);
  CHECK(e.message.find("capsule.obj.missing.obj") != std::string::npos);

  // Seams and metrics of the file's own UVs, a weights file's table.
  api::UvSeams us;
  REQUIRE(api::uv_seams_file(path, {}, &us).ok());
  CHECK(us.seam_edges > 0);
  CHECK(us.seams_json.find("\"seam_edges\"") != std::string::npos);
  std::string text;
  REQUIRE(api::evaluate_file(path, {}, &text).ok());
  CHECK(text.rfind("seamgen eval: ", 0) == 0);
  REQUIRE(api::describe_weights(std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/golden/model.sgw", false, &text).ok());
  CHECK(!text.empty());
}

TEST_CASE("dropped faces: CutResult::corner_uvs equals the written OBJ's vt, corner by corner", "[api][io]") {
  // A cube of 12 triangles plus a duplicate, a reversed (double-sided) and
  // a rotated copy, and a zero-area face: build_mesh drops the last four,
  // and the API and the OBJ writer fill their UVs by one rule.
  const std::string path = (std::filesystem::temp_directory_path() / "seamgen_api_dropped.obj").string();
  {
    std::ofstream f(path);
    for (int v = 0; v < 8; ++v) f << "v " << kCubeXyz[3 * v] << ' ' << kCubeXyz[3 * v + 1] << ' ' << kCubeXyz[3 * v + 2] << '\n';
    auto face = [&](int a, int b, int c) { f << "f " << a + 1 << ' ' << b + 1 << ' ' << c + 1 << '\n'; };
    for (int t = 0; t < 12; ++t) face(kCubeTris[3 * t], kCubeTris[3 * t + 1], kCubeTris[3 * t + 2]);
    face(kCubeTris[6], kCubeTris[7], kCubeTris[8]);     // 12: duplicate of 2
    face(kCubeTris[6], kCubeTris[8], kCubeTris[7]);     // 13: 2 reversed
    face(kCubeTris[10], kCubeTris[11], kCubeTris[9]);   // 14: 3 rotated
    f << "v 0.5 0 0\n";                                 // 8: on the edge 0-1
    face(0, 8, 1);                                      // 15: zero area (and a vertex no kept face has)
  }
  api::MeshFile file;
  REQUIRE(api::load_mesh_file(path, &file).ok());
  REQUIRE(file.face_count() == 16);
  std::unique_ptr<api::Engine> engine;
  REQUIRE(api::Engine::create({}, &engine).ok());
  for (uint64_t seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    api::FileCutOptions fo;
    fo.cut.threads = 1;
    fo.cut.seed = seed;
    std::unique_ptr<api::FileCut> cut;
    REQUIRE(api::FileCut::run(engine.get(), file, fo, &cut).ok());
    api::CutResult r;
    REQUIRE(engine->cut(file.input(), fo.cut, &r).ok());
    REQUIRE(r.corner_uvs.size() == 6 * 16);
    CHECK(r.repairs.duplicate_triangles + r.repairs.double_sided_triangles == 3);
    // The copies sit on their originals' UVs, vertex by vertex.
    auto uv = [&](int t, int k) { return std::array<double, 2>{r.corner_uvs[6 * t + 2 * k], r.corner_uvs[6 * t + 2 * k + 1]}; };
    for (int k = 0; k < 3; ++k) CHECK(uv(12, k) == uv(2, k));
    const int at13[3] = {0, 2, 1}, at14[3] = {1, 2, 0};
    for (int k = 0; k < 3; ++k) CHECK(uv(13, k) == uv(2, at13[k]));
    for (int k = 0; k < 3; ++k) CHECK(uv(14, k) == uv(3, at14[k]));
    // The OBJ: faces in input order, each corner's vt.
    std::string obj;
    REQUIRE(cut->obj(&obj).ok());
    std::istringstream in(obj);
    std::vector<std::array<double, 2>> vt;
    std::vector<std::array<long, 3>> faces;
    for (std::string line; std::getline(in, line);) {
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      if (tag == "vt") {
        std::array<double, 2> t{};
        ls >> t[0] >> t[1];
        vt.push_back(t);
      } else if (tag == "f") {
        std::array<long, 3> fv{};
        for (int k = 0; k < 3; ++k) {
          std::string c;
          ls >> c;
          const size_t s = c.find('/');
          REQUIRE(s != std::string::npos);
          fv[k] = std::stol(c.substr(s + 1)) - 1;
        }
        faces.push_back(fv);
      }
    }
    REQUIRE(faces.size() == 16);
    for (int t = 0; t < 16; ++t)
      for (int k = 0; k < 3; ++k) {
        INFO("face " << t << " corner " << k);
        REQUIRE(faces[t][k] >= 0);
        REQUIRE(static_cast<size_t>(faces[t][k]) < vt.size());
        CHECK(std::abs(vt[faces[t][k]][0] - uv(t, k)[0]) < 1e-6);
        CHECK(std::abs(vt[faces[t][k]][1] - uv(t, k)[1]) < 1e-6);
      }
  }
  std::filesystem::remove(path);
}

TEST_CASE("CutOptions::candidates: best of K per part, every candidate scored, the atlas valid", "[api]") {
  const Soup s = grid_cube(4);  // 192 triangles, one part
  api::CutOptions o;
  o.seed = 7;
  o.temperature = 1.0;  // candidates that differ
  const api::CutResult one = cut_ok(s.input(), o);
  CHECK(one.candidates.empty());
  o.candidates = 8;
  const api::CutResult best = cut_ok(s.input(), o);
  CHECK(best.metrics.valid);
  REQUIRE(best.candidates.size() == 8);
  int chosen = -1;
  double lowest = 1e9;
  for (const api::CandidateScore& c : best.candidates) {
    CHECK(c.component == 0);
    CHECK(c.charts >= 1);
    CHECK(c.distortion >= 1.0);
    CHECK(c.compactness > 0);
    CHECK(c.compactness <= 1);
    lowest = std::min(lowest, c.rank_sum);
    if (c.chosen) {
      CHECK(chosen == -1);
      chosen = c.candidate;
    }
  }
  REQUIRE(chosen >= 0);
  CHECK(best.candidates[chosen].rank_sum == lowest);
  // Candidate 0 is the seam set candidates = 1 gives: the same seams and,
  // scored on the same atlas, the same charts.
  CHECK(best.candidates[0].seam_edges == static_cast<int>(one.source_seam_edges.size() / 2));
  CHECK(best.candidates[0].charts == one.chart_count);
  if (chosen == 0) CHECK(best.seam_edges == one.seam_edges);
  else CHECK(best.chart_count == best.candidates[chosen].charts);
  // Options checked up front.
  o.greedy = true;
  api::CutResult r;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.greedy = false;
  o.candidates = 17;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.candidates = 0;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.candidates = 1;
  o.pack_splits = 17;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.pack_splits = -1;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.pack_splits = 3;
  o.merge_tiny = -1;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
  o.merge_tiny = 65;
  CHECK(api::cut(s.input(), o, &r).status == api::Status::kInvalidArgument);
}
