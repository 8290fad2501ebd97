// Seams the user steers: kept seams (a forced prefix of the decoder, always
// seams of the result), forbidden seams (masked out of the decoder, spared
// by the atlas unless a chart cannot be flattened without them, and then
// reported), sharp-edge and UV-seam constraints, through the decoder, the
// C++ API and the C API, on meshes whose right cut is known.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "test_meshes.h"
#include "model/generate.h"
#include "model/model.h"
#include "seamgen/seamgen.h"
#include "seamgen/seamgen_c.h"
#include "seams/seams.h"

namespace api = seamgen::api;
using seamgen::testing::Shape;
using Pair = std::pair<uint32_t, uint32_t>;

namespace {

struct Soup {
  std::vector<double> xyz;
  std::vector<uint32_t> tris;
  api::MeshInput input() const {
    api::MeshInput m;
    m.positions = xyz.data();
    m.position_type = api::RealType::kFloat64;
    m.vertex_count = xyz.size() / 3;
    m.indices = tris.data();
    m.triangle_count = tris.size() / 3;
    return m;
  }
};

Soup soup(const Shape& s) {
  Soup o;
  for (const auto& p : s.positions) o.xyz.insert(o.xyz.end(), {p[0], p[1], p[2]});
  for (const auto& t : s.tris)
    for (int v : t) o.tris.push_back(static_cast<uint32_t>(v));
  return o;
}

Pair key(uint32_t a, uint32_t b) { return {std::min(a, b), std::max(a, b)}; }

std::set<Pair> pairs_of(const std::vector<uint32_t>& flat) {
  std::set<Pair> s;
  for (size_t i = 0; i + 1 < flat.size(); i += 2) s.insert(key(flat[i], flat[i + 1]));
  return s;
}

std::vector<std::array<uint32_t, 2>> as_list(const std::set<Pair>& s) {
  std::vector<std::array<uint32_t, 2>> v;
  for (const auto& [a, b] : s) v.push_back({a, b});
  return v;
}

// Every edge of the shape (vertex pairs).
std::set<Pair> all_edges(const Shape& s) {
  std::set<Pair> e;
  for (const auto& t : s.tris)
    for (int k = 0; k < 3; ++k) e.insert(key(t[k], t[(k + 1) % 3]));
  return e;
}

// The edges of a named loop of the shape.
std::set<Pair> loop_edges(const Shape& s, size_t i) {
  std::set<Pair> e;
  const auto& l = s.named_loops.at(i);
  for (size_t k = 0; k + 1 < l.size(); ++k) e.insert(key(l[k], l[k + 1]));
  if (l.front() != l.back()) e.insert(key(l.back(), l.front()));
  return e;
}

api::CutResult cut_ok(const api::Engine& engine, const Soup& m, const api::CutOptions& o) {
  api::CutResult r;
  const api::Error e = engine.cut(m.input(), o, &r);
  INFO(e.message);
  REQUIRE(e.ok());
  REQUIRE(r.metrics.valid);
  return r;
}

const api::Engine& engine() {
  static std::unique_ptr<api::Engine> e = [] {
    std::unique_ptr<api::Engine> made;
    const api::Error err = api::Engine::create({}, &made);
    REQUIRE(err.ok());
    return made;
  }();
  return *e;
}

bool includes(const std::set<Pair>& big, const std::set<Pair>& small) {
  return std::includes(big.begin(), big.end(), small.begin(), small.end());
}
bool disjoint(const std::set<Pair>& a, const std::set<Pair>& b) {
  for (const Pair& p : b)
    if (a.count(p)) return false;
  return true;
}

}  // namespace

TEST_CASE("decoder: a forced prefix is emitted as given and forbidden edges are never emitted", "[constraints]") {
  const Shape s = seamgen::testing::cylinder_loop_cut(12);
  seamgen::InputMesh in = seamgen::testing::without_uvs(s);
  seamgen::Mesh mesh = seamgen::build_mesh(in, {}, nullptr);
  auto model = seamgen::Model::default_model();
  // Kept: the middle ring; forbidden: the vertical line's edges.
  std::vector<int> keep, forbid;
  const std::set<Pair> ring = loop_edges(s, 1);
  std::set<Pair> vertical;
  for (const auto& [a, b] : s.seams)
    if (!ring.count({a, b}) && !loop_edges(s, 0).count({a, b}) && !loop_edges(s, 2).count({a, b}))
      vertical.insert({a, b});
  REQUIRE(!vertical.empty());
  for (const auto& [a, b] : ring) keep.push_back(mesh.find_edge(mesh.input_to_vertex[a], mesh.input_to_vertex[b]));
  for (const auto& [a, b] : vertical)
    forbid.push_back(mesh.find_edge(mesh.input_to_vertex[a], mesh.input_to_vertex[b]));
  for (int e : keep) REQUIRE(e >= 0);
  for (int e : forbid) REQUIRE(e >= 0);
  for (uint64_t seed : {0ull, 1ull, 2ull, 3ull}) {
    seamgen::GenerateOptions go;
    go.seed = seed;
    go.temperature = 1.0;  // a hot sampler tries many edges
    go.threads = 1;
    go.keep_edges = keep;
    go.forbid_edges = forbid;
    const seamgen::GenerateResult r = seamgen::generate_seams(*model, mesh, go);
    REQUIRE(r.parts.size() == 1);
    // The sequence starts with the kept ring, in ChainingSeams order, then
    // [EOC] (tokens are in the part's vertex ids, chains in the mesh's).
    std::vector<int> sorted_keep = keep;
    std::sort(sorted_keep.begin(), sorted_keep.end());
    const std::vector<seamgen::Chain> kept_chains = seamgen::chaining_seams(mesh, sorted_keep);
    const std::vector<seamgen::Chain>& chains = r.parts[0].chains;
    REQUIRE(chains.size() >= kept_chains.size());
    // The last kept chain may have been extended by the model.
    for (size_t i = 0; i + 1 < kept_chains.size(); ++i) CHECK(chains[i].verts == kept_chains[i].verts);
    const std::vector<int>& last = kept_chains.back().verts;
    REQUIRE(chains[kept_chains.size() - 1].verts.size() >= last.size());
    CHECK(std::equal(last.begin(), last.end(), chains[kept_chains.size() - 1].verts.begin()));
    std::vector<int> comp;
    seamgen::connected_components(mesh, comp);
    const seamgen::Mesh part = seamgen::extract_component(mesh, comp, 0, nullptr);
    const std::vector<int>& tok = r.parts[0].tokens;
    // Every step an edge of the part, none twice (the decoder's masks).
    const std::vector<seamgen::Chain> part_chains = seamgen::chains_from_tokens(tok);
    size_t steps = 0;
    for (const seamgen::Chain& c : part_chains) steps += c.num_edges();
    CHECK(seamgen::chain_edges(part, part_chains).size() == steps);
    CHECK(tok.size() > static_cast<size_t>(kept_chains[0].verts.size()));
    const std::vector<int> got = seamgen::chain_edges(mesh, r.chains());
    for (int e : keep) CHECK(std::binary_search(got.begin(), got.end(), e));
    for (int e : forbid) CHECK(!std::binary_search(got.begin(), got.end(), e));
  }
  // Without constraints the same call differs (the constraints do something).
  seamgen::GenerateOptions plain;
  plain.temperature = 1.0;
  plain.threads = 1;
  const std::vector<int> free_seams = seamgen::chain_edges(mesh, seamgen::generate_seams(*model, mesh, plain).chains());
  seamgen::GenerateOptions kept = plain;
  kept.keep_edges = keep;
  kept.forbid_edges = forbid;
  CHECK(seamgen::chain_edges(mesh, seamgen::generate_seams(*model, mesh, kept).chains()) != free_seams);
  // An edge both kept and forbidden is refused.
  kept.forbid_edges.push_back(keep[0]);
  CHECK_THROWS_WITH(seamgen::generate_seams(*model, mesh, kept), Catch::Contains("both kept and forbidden"));
}

TEST_CASE("kept seams are always final seams, with the model and with given edges", "[constraints]") {
  const Shape s = seamgen::testing::cylinder_loop_cut(12);
  const Soup m = soup(s);
  // An artist's seams: the top and bottom rings (the caps come off).
  std::set<Pair> kept = loop_edges(s, 0);
  const std::set<Pair> bottom = loop_edges(s, 2);
  kept.insert(bottom.begin(), bottom.end());
  for (uint64_t seed : {0ull, 5ull}) {
    api::CutOptions o;
    o.seed = seed;
    o.keep_seams = as_list(kept);
    const api::CutResult r = cut_ok(engine(), m, o);
    CHECK(includes(pairs_of(r.seam_edges), kept));
    CHECK(r.kept_edge_count == kept.size());
    CHECK(r.forced_edges.empty());
  }
  // With the seams given as edges, kept ones are added.
  api::CutOptions o;
  o.seams = api::SeamSource::kEdges;
  o.seam_edges = as_list(loop_edges(s, 1));
  o.keep_seams = as_list(kept);
  const api::CutResult r = cut_ok(engine(), m, o);
  CHECK(includes(pairs_of(r.source_seam_edges), kept));
  CHECK(includes(pairs_of(r.seam_edges), kept));
  CHECK(includes(pairs_of(r.seam_edges), loop_edges(s, 1)));
}

TEST_CASE("forbidden seams are not cut where another cut opens the chart", "[constraints]") {
  const Shape s = seamgen::testing::cylinder_loop_cut(12);
  const Soup m = soup(s);
  // Given seams: the three rings and the vertical line (a valid layout). The
  // line is forbidden: the side bands are tubes and must be opened elsewhere.
  std::set<Pair> vertical;
  std::set<Pair> rings;
  for (size_t i = 0; i < 3; ++i) {
    const std::set<Pair> l = loop_edges(s, i);
    rings.insert(l.begin(), l.end());
  }
  for (const auto& [a, b] : s.seams)
    if (!rings.count(key(a, b))) vertical.insert(key(a, b));
  REQUIRE(!vertical.empty());
  api::CutOptions o;
  o.seams = api::SeamSource::kEdges;
  o.seam_edges = as_list(std::set<Pair>(s.seams.begin(), s.seams.end()));
  const api::CutResult free_cut = cut_ok(engine(), m, o);
  CHECK(includes(pairs_of(free_cut.seam_edges), vertical));  // unconstrained, the line is cut
  o.forbid_seams = as_list(vertical);
  const api::CutResult r = cut_ok(engine(), m, o);
  CHECK(disjoint(pairs_of(r.seam_edges), vertical));
  CHECK(r.forced_edges.empty());
  CHECK(r.forbidden_edge_count == vertical.size());
  CHECK(r.added_edges > 0);  // the tubes were opened along other edges
  // And with the model: no forbidden edge in the result either.
  for (uint64_t seed : {0ull, 1ull, 2ull}) {
    api::CutOptions mo;
    mo.seed = seed;
    mo.temperature = 1.0;
    mo.forbid_seams = as_list(vertical);
    const api::CutResult mr = cut_ok(engine(), m, mo);
    CHECK(disjoint(pairs_of(mr.seam_edges), vertical));
    CHECK(mr.forced_edges.empty());
  }
}

TEST_CASE("a torus forbidden all over is cut anyway, and the forced edges are reported", "[constraints]") {
  const Shape s = seamgen::testing::torus_two_loops(16, 8);
  const Soup m = soup(s);
  const std::set<Pair> every = all_edges(s);
  api::CutOptions o;
  o.forbid_seams = as_list(every);
  const api::CutResult r = cut_ok(engine(), m, o);
  // A torus has a handle: some cut is needed, and every one of them is a
  // forbidden edge, reported as forced.
  const std::set<Pair> forced = pairs_of(r.forced_edges);
  CHECK(!forced.empty());
  CHECK(forced == pairs_of(r.seam_edges));
  CHECK(includes(every, forced));
  CHECK(r.source_seam_edges.empty());  // the model could choose nothing
  // Forbidding only one loop's edges: the other loop is free, so the handle
  // is opened without touching a forbidden edge? Not always possible for
  // both loops, but the forced edges are always a subset of the forbidden.
  api::CutOptions half;
  half.forbid_seams = as_list(loop_edges(s, 0));
  const api::CutResult h = cut_ok(engine(), m, half);
  CHECK(includes(loop_edges(s, 0), pairs_of(h.forced_edges)));
  const std::set<Pair> seams = pairs_of(h.seam_edges);
  std::set<Pair> cut_forbidden;
  for (const Pair& p : loop_edges(s, 0))
    if (seams.count(p)) cut_forbidden.insert(p);
  CHECK(cut_forbidden == pairs_of(h.forced_edges));
}

TEST_CASE("keep_sharp_degrees keeps the hard edges: a cube falls into its six faces", "[constraints]") {
  const Shape s = seamgen::testing::cube_cross();
  const Soup m = soup(s);
  api::CutOptions o;
  o.keep_sharp_degrees = 45;
  const api::CutResult r = cut_ok(engine(), m, o);
  // The 12 cube edges are at 90 degrees, the face diagonals flat.
  std::set<Pair> cube_edges;
  for (const Pair& p : all_edges(s)) {
    const auto& a = s.positions[p.first];
    const auto& b = s.positions[p.second];
    int differ = 0;
    for (int k = 0; k < 3; ++k) differ += a[k] != b[k];
    if (differ == 1) cube_edges.insert(p);
  }
  REQUIRE(cube_edges.size() == 12);
  CHECK(r.kept_edge_count == 12);
  CHECK(includes(pairs_of(r.seam_edges), cube_edges));
  CHECK(r.chart_count == 6);
  // Forbidden wins over sharp: forbid one cube edge, it is not kept.
  api::CutOptions f = o;
  f.forbid_seams = {{cube_edges.begin()->first, cube_edges.begin()->second}};
  const api::CutResult rf = cut_ok(engine(), m, f);
  CHECK(rf.kept_edge_count == 11);
  CHECK(!pairs_of(rf.seam_edges).count(*cube_edges.begin()));
  // Out of range.
  api::CutOptions bad;
  bad.keep_sharp_degrees = 200;
  api::CutResult out;
  CHECK(engine().cut(m.input(), bad, &out).status == api::Status::kInvalidArgument);
}

TEST_CASE("keep_uv_seams: the input UVs' seams stay and the model adds to them", "[constraints]") {
  const Shape s = seamgen::testing::cylinder_loop_cut(12);
  const seamgen::InputMesh in = seamgen::testing::with_uvs(s, false);
  // with_uvs on shared vertices gives per-corner UVs.
  Soup m = soup(s);
  std::vector<float> uv;
  for (size_t t = 0; t < in.num_faces(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto& c = in.corner_uv[in.face_offsets[t] + k];
      uv.push_back(static_cast<float>(c[0]));
      uv.push_back(static_cast<float>(c[1]));
    }
  api::MeshInput mi = m.input();
  mi.uvs = uv.data();
  mi.uv_layout = api::UvLayout::kPerCorner;
  api::CutOptions o;
  o.keep_uv_seams = true;
  api::CutResult r;
  const api::Error e = engine().cut(mi, o, &r);
  INFO(e.message);
  REQUIRE(e.ok());
  CHECK(r.metrics.valid);
  // Every seam of the layout whose chain has two or more edges shows in the UVs.
  std::set<Pair> uv_seams;
  for (size_t i = 0; i < 3; ++i) {
    const std::set<Pair> l = loop_edges(s, i);
    uv_seams.insert(l.begin(), l.end());
  }
  CHECK(includes(pairs_of(r.seam_edges), uv_seams));
  CHECK(r.kept_edge_count >= uv_seams.size());
  // Without UVs it is an error.
  api::CutResult r2;
  CHECK(engine().cut(m.input(), o, &r2).status == api::Status::kInvalidMesh);
}

TEST_CASE("bad constraints: one line naming the edge, nothing returned", "[constraints]") {
  const Shape s = seamgen::testing::cube_cross();
  const Soup m = soup(s);
  const Pair e = *s.seams.begin();
  api::CutOptions o;
  o.keep_seams = {{e.first, e.second}};
  o.forbid_seams = {{e.second, e.first}};
  api::CutResult r;
  api::Error err = engine().cut(m.input(), o, &r);
  CHECK(err.status == api::Status::kInvalidArgument);
  CHECK_THAT(err.message, Catch::Contains("both kept and forbidden") &&
                              Catch::Contains("(" + std::to_string(e.first) + ", " + std::to_string(e.second) + ")"));
  CHECK(r.corner_uvs.empty());
  api::CutOptions o2;
  o2.keep_seams = {{0, 99}};
  err = engine().cut(m.input(), o2, &r);
  CHECK(err.status == api::Status::kInvalidArgument);
  CHECK_THAT(err.message, Catch::Contains("kept seam edge 0") && Catch::Contains("out of range"));
  // Two vertices of the cube that share no edge (opposite corners).
  uint32_t far = 0;
  for (uint32_t v = 1; v < s.positions.size(); ++v) {
    const auto& a = s.positions[0];
    const auto& b = s.positions[v];
    if (a[0] != b[0] && a[1] != b[1] && a[2] != b[2]) far = v;
  }
  REQUIRE(far != 0);
  api::CutOptions o3;
  o3.forbid_seams = {{0, far}};
  err = engine().cut(m.input(), o3, &r);
  CHECK(err.status == api::Status::kInvalidArgument);
  CHECK_THAT(err.message, Catch::Contains("forbidden seam edge 0") && Catch::Contains("is not an edge of the mesh"));
}

TEST_CASE("the C API passes kept and forbidden seams and returns the forced edges", "[constraints][c]") {
  const Shape s = seamgen::testing::torus_two_loops(16, 8);
  const Soup m = soup(s);
  std::vector<uint32_t> forbid;
  for (const auto& [a, b] : all_edges(s)) forbid.insert(forbid.end(), {a, b});
  seamgen_engine* eng = nullptr;
  REQUIRE(seamgen_engine_create(nullptr, &eng) == SEAMGEN_OK);
  seamgen_mesh cm;
  seamgen_mesh_init(&cm);
  cm.positions = m.xyz.data();
  cm.position_type = SEAMGEN_FLOAT64;
  cm.vertex_count = m.xyz.size() / 3;
  cm.indices = m.tris.data();
  cm.triangle_count = m.tris.size() / 3;
  seamgen_options o;
  seamgen_options_init(&o);
  CHECK(o.keep_seams == nullptr);
  CHECK(o.keep_sharp_degrees == 0);
  o.forbid_seams = forbid.data();
  o.forbid_seam_count = forbid.size() / 2;
  seamgen_result* r = nullptr;
  REQUIRE(seamgen_cut(eng, &cm, &o, &r) == SEAMGEN_OK);
  size_t n = 0;
  const uint32_t* forced = seamgen_result_forced_edges(r, &n);
  CHECK(n > 0);
  REQUIRE(forced != nullptr);
  size_t seams = 0;
  seamgen_result_seam_edges(r, &seams);
  CHECK(seams == n);
  seamgen_result_destroy(r);
  o.forbid_seams = nullptr;  // a count without ids is an error
  CHECK(seamgen_cut(eng, &cm, &o, &r) == SEAMGEN_ERROR_INVALID_ARGUMENT);
  seamgen_engine_destroy(eng);
}
