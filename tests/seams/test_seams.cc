// Seams from UVs, chain tracing, canonical order, tokens.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <random>
#include <filesystem>
#include <fstream>
#include <set>

#include "seams/dataset.h"
#include "mesh/mesh.h"
#include "seams/seams.h"
#include "test_meshes.h"

using namespace seamgen;
using namespace seamgen::testing;

namespace {

struct Cut {
  Mesh mesh;
  std::vector<int> seams;
  std::vector<Chain> chains;
};

Cut cut(const InputMesh& in) {
  Cut c;
  c.mesh = build_mesh(in, BuildOptions{}, nullptr);
  c.seams = seam_edges_from_uv(c.mesh);
  c.chains = chaining_seams(c.mesh, c.seams);
  return c;
}

std::set<std::pair<int, int>> edge_pairs(const Mesh& m, const std::vector<int>& es) {
  std::set<std::pair<int, int>> s;
  for (int e : es) {
    const int a = m.vertex_input[m.edges[e][0]], b = m.vertex_input[m.edges[e][1]];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

int chart_count(const Mesh& m, const std::vector<int>& seams) { return count_uv_islands(m, seams); }

// The chain's vertices in input ids.
std::vector<std::vector<int>> input_chains(const Cut& c) {
  std::vector<std::vector<int>> out;
  for (const Chain& ch : c.chains) {
    std::vector<int> v;
    for (int x : ch.verts) v.push_back(c.mesh.vertex_input[x]);
    out.push_back(v);
  }
  return out;
}

bool same_cycle(std::vector<int> chain, std::vector<int> ring) {
  if (chain.size() != ring.size() + 1 || chain.front() != chain.back()) return false;
  chain.pop_back();
  std::sort(chain.begin(), chain.end());
  std::sort(ring.begin(), ring.end());
  return chain == ring;
}

void check_sequence(const Cut& c) {
  const std::vector<int> tok = tokens_from_chains(c.chains);
  INFO(validate_tokens(c.mesh, tok));
  CHECK(validate_tokens(c.mesh, tok).empty());
  // the chains cover exactly the seams, each edge once
  size_t steps = 0;
  for (const Chain& ch : c.chains) steps += ch.num_edges();
  CHECK(steps == c.seams.size());
  CHECK(chain_edges(c.mesh, c.chains) == c.seams);
  for (const Chain& ch : c.chains) {
    CHECK(ch.loop == (ch.verts.front() == ch.verts.back()));
    if (ch.loop) {
      std::set<int> distinct(ch.verts.begin(), ch.verts.end());
      CHECK(distinct.size() == ch.verts.size() - 1);  // simple loop
      CHECK(distinct.size() >= 3);
    }
  }
}

}  // namespace

TEST_CASE("cube unwrapped as a cross: 7 seam edges, one chart", "[seams]") {
  const Shape s = cube_cross();
  const Cut c = cut(with_uvs(s));
  CHECK(c.seams.size() == 7);
  CHECK(edge_pairs(c.mesh, c.seams) == s.seams);
  CHECK(chart_count(c.mesh, c.seams) == 1);
  check_sequence(c);
  // cube corners are right angles: no junction pairs, so no chain passes
  // through a vertex with three seam edges
  for (const Chain& ch : c.chains) CHECK_FALSE(ch.loop);
}

TEST_CASE("cylinder: loop cut, cap seams and a vertical cut", "[seams]") {
  const Shape s = cylinder_loop_cut();
  const Cut c = cut(with_uvs(s));
  CHECK(edge_pairs(c.mesh, c.seams) == s.seams);
  check_sequence(c);
  const auto ch = input_chains(c);
  REQUIRE(ch.size() == 4);
  // middle loop first (perfect balance), then the bottom half's cap loop
  // (tie in area, broken by the smaller position), then the top cap loop,
  // then the open vertical chain.
  CHECK(same_cycle(ch[0], s.named_loops[0]));
  CHECK(same_cycle(ch[1], s.named_loops[1]));
  CHECK(same_cycle(ch[2], s.named_loops[2]));
  CHECK_FALSE(c.chains[3].loop);
  CHECK(c.chains[3].num_edges() == 4);
  // the vertical chain runs straight through the middle loop's vertex and
  // starts at its lower end (smaller y at equal x)
  CHECK(c.mesh.positions[c.chains[3].verts.front()][1] == Approx(0.0));
  // 4 charts: two caps, two side bands (each opened by the vertical cut)
  CHECK(chart_count(c.mesh, c.seams) == 4);
}

TEST_CASE("capsule character: nested loop cuts in canonical order", "[seams]") {
  const Shape s = capsule_character();
  const Cut c = cut(with_uvs(s));
  check_sequence(c);
  const auto ch = input_chains(c);
  REQUIRE(ch.size() == 5);
  // By construction (side area P per unit height, cap area C < P):
  // y=6 halves the whole; the two halves tie, the lower one (smaller
  // position) goes first: y=3 (r = 3P/(C+3P)) beats y=1.5; then the upper
  // half (now the largest) gets y=9; then the bottom piece (ties with the
  // top piece, smaller position) gets y=1.5; the top piece gets y=10.5.
  for (size_t i = 0; i < 5; ++i) {
    INFO("loop " << i);
    CHECK(c.chains[i].loop);
    CHECK(same_cycle(ch[i], s.named_loops[i]));
  }
  // a loop starts at its smallest position and goes towards the smaller neighbour
  for (const Chain& l : c.chains) {
    for (int v : l.verts) CHECK_FALSE(position_less(c.mesh.positions[v], c.mesh.positions[l.verts[0]]));
    CHECK(position_less(c.mesh.positions[l.verts[1]], c.mesh.positions[l.verts[l.verts.size() - 2]]));
  }
  // the token sequence: vertex v -> v + 2, [EOC] between chains, [EOS] last
  const auto tok = tokens_from_chains(c.chains);
  CHECK(tok.back() == kEOS);
  CHECK(std::count(tok.begin(), tok.end(), kEOC) == 4);
  CHECK(tok[0] == c.chains[0].verts[0] + kVertexToken);
}

TEST_CASE("torus: loops that split nothing follow, longest first", "[seams]") {
  const Shape s = torus_two_loops();
  const Cut c = cut(with_uvs(s));
  CHECK(edge_pairs(c.mesh, c.seams) == s.seams);
  check_sequence(c);
  const auto ch = input_chains(c);
  REQUIRE(ch.size() == 2);
  CHECK(same_cycle(ch[0], s.named_loops[0]));  // outer equator, length ~ 2π·2.6
  CHECK(same_cycle(ch[1], s.named_loops[1]));  // meridian, length ~ 2π·0.6
  // cutting both opens the torus into one chart
  CHECK(chart_count(c.mesh, c.seams) == 1);
}

TEST_CASE("a walk through a junction twice is split into a simple loop", "[seams]") {
  // A "6": a seam loop around the capsule's y=3 ring plus a tail from the ring
  // down to the y=1 ring, all one walk through the junction.
  Shape s = capsule_character();
  s.seams.clear();
  s.named_loops.clear();
  const int n = 12;
  auto ring = [&](double y, int k) { return int(y * 2) * n + (k % n); };
  for (int k = 0; k < n; ++k) add_seam(s, ring(3, k), ring(3, k + 1));
  for (double y = 1; y < 3; y += 0.5) add_seam(s, ring(y, 0), ring(y + 0.5, 0));
  const Cut c = cut(with_uvs(s));
  check_sequence(c);
  REQUIRE(c.chains.size() == 2);
  CHECK(c.chains[0].loop);
  CHECK(c.chains[0].num_edges() == 12);
  CHECK_FALSE(c.chains[1].loop);
  CHECK(c.chains[1].num_edges() == 4);
}

// The junction pairing as specified: every pair of ends sorted by cosine,
// then by the far positions (smaller first within a pair), then in index
// order (a stable sort of the pairs as generated); greedy below 90°.
static std::vector<std::pair<int, int>> pair_by_sorting(const std::vector<Vec3>& dir, const std::vector<Vec3>& far) {
  struct P {
    double c;
    int a, b;
  };
  std::vector<P> ps;
  const int k = static_cast<int>(dir.size());
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) {
      P p{dir[i][0] * dir[j][0] + dir[i][1] * dir[j][1] + dir[i][2] * dir[j][2], i, j};
      if (position_less(far[p.b], far[p.a])) std::swap(p.a, p.b);
      ps.push_back(p);
    }
  std::stable_sort(ps.begin(), ps.end(), [&](const P& x, const P& y) {
    if (x.c != y.c) return x.c < y.c;
    if (far[x.a] != far[y.a]) return position_less(far[x.a], far[y.a]);
    return position_less(far[x.b], far[y.b]);
  });
  std::vector<uint8_t> used(k, 0);
  std::vector<std::pair<int, int>> out;
  for (const P& p : ps) {
    if (!(p.c < 0)) break;
    if (used[p.a] || used[p.b]) continue;
    used[p.a] = used[p.b] = 1;
    out.push_back({std::min(p.a, p.b), std::max(p.a, p.b)});
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST_CASE("junction pairing equals the greedy over all sorted pairs", "[seams][junction]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  auto unit = [](Vec3 d) {
    const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return Vec3{d[0] / l, d[1] / l, d[2] / l};
  };
  int cases = 0, paired = 0;
  for (int k : {3, 4, 5, 7, 12, 33, 200, 2000}) {
    for (int trial = 0; trial < (k > 100 ? 2 : 40); ++trial) {
      const int kind = trial % 4;  // 0 3D, 1 planar, 2 repeated directions, 3 a fan's half-plane
      std::vector<Vec3> dir(k), far(k);
      for (int i = 0; i < k; ++i) {
        Vec3 d{U(rng), U(rng), kind == 1 || kind == 3 ? 0.0 : U(rng)};
        if (kind == 2 && i > 0 && i % 3 == 0) d = dir[(i * 7) % i];  // exact ties in cosine
        if (kind == 3) d = {std::cos(3.14159 * (i + 0.5) / k), std::sin(3.14159 * (i + 0.5) / k), 0};
        dir[i] = kind == 2 && i > 0 && i % 3 == 0 ? d : unit(d);
        far[i] = kind == 2 && i % 5 == 0 ? Vec3{0, 0, 1} : Vec3{dir[i][0], dir[i][1], dir[i][2]};
      }
      auto got = detail::pair_junction_ends(dir, far);
      for (auto& p : got)
        if (p.first > p.second) std::swap(p.first, p.second);
      std::sort(got.begin(), got.end());
      const auto want = pair_by_sorting(dir, far);
      REQUIRE(got == want);
      ++cases;
      paired += static_cast<int>(got.size());
    }
  }
  CHECK(cases > 100);
  CHECK(paired > 2000);  // the cases pair something, not only nothing
}

TEST_CASE("renumbering the vertices renumbers the sequence and nothing else", "[seams][invariance]") {
  for (const Shape& s : {cube_cross(), cylinder_loop_cut(), capsule_character(), torus_two_loops()}) {
    const InputMesh base = with_uvs(s);
    const Cut ref = cut(base);
    const auto ref_chains = input_chains(ref);
    std::mt19937 rng(1234);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<int> perm(base.positions.size());
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);  // old id -> new id
      InputMesh p = base;
      for (size_t v = 0; v < perm.size(); ++v) p.positions[perm[v]] = base.positions[v];
      for (auto& cv : p.corner_vertex) cv = perm[cv];
      const Cut c = cut(p);
      const auto got = input_chains(c);
      REQUIRE(got.size() == ref_chains.size());
      for (size_t i = 0; i < got.size(); ++i) {
        std::vector<int> expect;
        for (int v : ref_chains[i]) expect.push_back(perm[v]);
        CHECK(got[i] == expect);
      }
    }
  }
}

TEST_CASE("seams from UVs: boundary edges and UV-less faces", "[seams]") {
  // Two triangles of a square sharing the diagonal, then variations.
  InputMesh in;
  in.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  in.add_face({0, 1, 2}, {{{0, 0}}, {{1, 0}}, {{1, 1}}});
  in.add_face({0, 2, 3}, {{{0, 0}}, {{1, 1}}, {{0, 1}}});
  Mesh m = build_mesh(in, BuildOptions{}, nullptr);
  CHECK(seam_edges_from_uv(m).empty());  // boundary edges are never seams
  InputMesh moved = in;
  moved.corner_uv[4] = {0.5, 0.5};  // the second face disagrees at vertex 2
  m = build_mesh(moved, BuildOptions{}, nullptr);
  auto s = seam_edges_from_uv(m);
  REQUIRE(s.size() == 1);
  CHECK(m.edges[s[0]] == std::array<int, 2>{0, 2});
  InputMesh tiny = in;
  tiny.corner_uv[4] = {1 + 1e-7, 1};  // within tolerance
  m = build_mesh(tiny, BuildOptions{}, nullptr);
  CHECK(seam_edges_from_uv(m).empty());
  InputMesh half;
  half.positions = in.positions;
  half.add_face({0, 1, 2}, {{{0, 0}}, {{1, 0}}, {{1, 1}}});
  half.add_face({0, 2, 3});
  m = build_mesh(half, BuildOptions{}, nullptr);
  CHECK(seam_edges_from_uv(m).size() == 1);
}

TEST_CASE("the token validator enforces the decoder's grammar and masks", "[seams][tokens]") {
  const Mesh m = build_mesh(without_uvs(capsule_character()), BuildOptions{}, nullptr);
  const int n = 12;
  auto V = [&](int ring_idx, int k) { return ring_idx * n + (k % n) + kVertexToken; };
  CHECK(validate_tokens(m, {kEOS}).empty());
  CHECK(validate_tokens(m, {V(2, 0), V(2, 1), V(2, 2), kEOC, V(5, 0), V(6, 0), kEOS}).empty());
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 1)}), Catch::Contains("does not end"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 5), kEOS}), Catch::Contains("not a mesh edge"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 1), V(2, 0), kEOS}), Catch::Contains("backtrack"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 1), kEOC, V(2, 1), V(2, 0), kEOS}), Catch::Contains("twice"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 1), kEOC, kEOS}), Catch::Contains("chain start"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), kEOC, V(2, 1), V(2, 2), kEOS}), Catch::Contains("without an edge"));
  CHECK_THAT(validate_tokens(m, {kEOC, V(2, 1), V(2, 2), kEOS}), Catch::Contains("chain start"));
  CHECK_THAT(validate_tokens(m, {V(2, 0), V(2, 1), kEOS, kEOS}), Catch::Contains("before the end"));
  CHECK_THAT(validate_tokens(m, {100000, V(2, 1), kEOS}), Catch::Contains("out of range"));
}

// Regenerates the bundled example (hidden; run by hand):
//   build/tests/seams/test_seams "[.example]"
TEST_CASE("write the bundled example mesh", "[.example]") {
  write_obj(std::string(SEAMGEN_SOURCE_DIR) + "/apps/examples/capsule.obj", capsule_uv_layout());
}

TEST_CASE("the capsule's UV layout has the seams it was drawn with", "[seams]") {
  const Cut c = cut(capsule_uv_layout());
  check_sequence(c);
  // five loops, then the vertical seam through the middle bands
  REQUIRE(c.chains.size() == 6);
  const Shape s = capsule_character();
  for (size_t i = 0; i < 5; ++i) CHECK(c.chains[i].loop);
  CHECK_FALSE(c.chains[5].loop);
  CHECK(c.chains[5].num_edges() == 18);  // y = 1.5 .. 10.5 in steps of 0.5
  CHECK(c.seams.size() == 5 * 12 + 18);
  CHECK(chart_count(c.mesh, c.seams) == 6);
  // the layout stays inside the unit square
  for (const auto& uv3 : c.mesh.tri_uv)
    for (const auto& uv : uv3) {
      CHECK(uv[0] > 0);
      CHECK(uv[0] < 1);
      CHECK(uv[1] > 0);
      CHECK(uv[1] < 1);
    }
}

// Regenerates the committed dataset fixture meshes (hidden; run by hand):
//   build/tests/seams/test_seams "[.fixture]"
// tests/data/fixture/ then holds OBJ files and manifest.jsonl; the expected
// outcome per part is written in tests/apps/check_dataset.py.
TEST_CASE("write the dataset fixture meshes", "[.fixture]") {
  const std::string dir = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/fixture";
  std::filesystem::create_directories(dir);
  std::ofstream man(dir + "/manifest.jsonl");
  auto emit = [&](const std::string& name, const InputMesh& m, const std::string& family, const std::string& split) {
    write_obj(dir + "/" + name + ".obj", m);
    man << "{\"obj\": \"" << name << ".obj\", \"source\": \"fixture\", \"source_file\": \"" << name
        << ".obj\", \"family\": \"" << family << "\", \"split\": \"" << split << "\"}\n";
  };
  // capsules at 8..16 segments: 5 parts, one file
  InputMesh caps;
  for (int i = 0; i < 5; ++i) append(caps, capsule_uv_layout(8 + 2 * i), {4.0 * i, 0, 0});
  emit("capsules", caps, "capsule", "train");
  // cylinders at 6..24 segments: 10 parts
  InputMesh cyl;
  for (int i = 0; i < 10; ++i) append(cyl, with_uvs(cylinder_loop_cut(6 + 2 * i)), {0, 0, 4.0 * i});
  emit("cylinders", cyl, "cylinder", "train");
  // tori: 6 parts, validation family
  InputMesh tor;
  for (int i = 0; i < 6; ++i) append(tor, with_uvs(torus_two_loops(12 + 2 * i, 6 + i)), {8.0 * i, 5, 0});
  emit("tori", tor, "torus", "val");
  // cube crosses: the second and third are scaled and moved copies of the
  // first (duplicates once normalised)
  InputMesh cubes;
  append(cubes, with_uvs(cube_cross()), {0, 0, 0});
  InputMesh big = with_uvs(cube_cross());
  for (auto& p : big.positions) p = {p[0] * 3, p[1] * 3, p[2] * 3};
  append(cubes, big, {5, 0, 0});
  append(cubes, with_uvs(cube_cross()), {0, 0, -7});
  emit("cubes", cubes, "cube", "train");
  // rejected parts: a palette (every UV one point), a closed part without
  // seams, a part too small, a part with faces lacking UVs
  InputMesh bad;
  InputMesh palette = with_uvs(capsule_character());
  for (auto& uv : palette.corner_uv) uv = {0.001 * std::round(uv[0] / 3.0), 0.5};  // one point per wedge
  append(bad, palette, {0, 0, 0});
  Shape plain = torus_two_loops();
  plain.seams.clear();
  append(bad, with_uvs(plain), {0, 10, 0});
  InputMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.add_face({0, 1, 2, 3}, {{{0, 0}}, {{1, 0}}, {{1, 1}}, {{0, 1}}});
  append(bad, quad, {0, -10, 0});
  InputMesh partial = with_uvs(cylinder_loop_cut());
  for (size_t c = 0; c < 6; ++c) partial.corner_has_uv[c] = 0;
  append(bad, partial, {10, 10, 10});
  emit("rejects", bad, "rejects", "train");
}
