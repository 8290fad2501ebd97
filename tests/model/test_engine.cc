// Engine parity tests against the trainer's golden vectors
// (tests/data/golden/, written by tests/data/golden/regenerate.sh with
// trainer/golden.py): every encoder stage, every decoder step, the logits and
// masks, the greedy and sampled sequences, for the f32 and bf16 weights; then
// shape-check errors, the whole-mesh pipeline and thread-count independence.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "base/error.h"
#include "model/generate.h"
#include "seamgen/kernels/kernels.h"
#include "mesh/mesh.h"
#include "model/model.h"
#include "model/rng.h"
#include "seamgen/prepacked.h"
#include "seamgen/weights.h"

#include "golden_tensors.h"

// Counts heap allocations, to check that a decode step allocates nothing.
// (GCC cannot see that the replaced new and delete match.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace {

namespace wf = seamgen::weights;
using seamgen::Model;
using seamgen::Session;

const std::string kDir = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/golden/";

const wf::WeightsFile& golden() {
  static wf::WeightsFile f = [] {
    auto r = wf::WeightsFile::open(kDir + "golden.sgw");
    if (!r.ok()) FAIL(r.status().message());
    return std::move(*r);
  }();
  return f;
}

std::vector<float> gf(const std::string& name) {
  auto t = golden().tensor(name);
  REQUIRE(t.ok());
  std::vector<float> v(t->numel());
  if (t->dtype == wf::DType::f32) {
    REQUIRE(wf::to_f32(*t, v).ok());
  } else if (t->dtype == wf::DType::u8) {
    const uint8_t* p = static_cast<const uint8_t*>(t->data);
    for (size_t i = 0; i < v.size(); ++i) v[i] = p[i];
  } else {
    const int32_t* p = static_cast<const int32_t*>(t->data);
    for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(p[i]);
  }
  return v;
}

std::vector<int> gi(const std::string& name) { return golden_tensors::i32(golden(), name); }

int n_meshes() { return static_cast<int>(*golden().metadata().get_i64("golden.meshes")); }

struct GoldenPart {
  std::vector<float> positions, normals, points;
  std::vector<int> ring_offsets, ring, faces;
  seamgen::PartInput input() const {
    seamgen::PartInput in;
    in.n_vertices = static_cast<int>(positions.size() / 3);
    in.positions = positions.data();
    in.normals = normals.data();
    in.ring_offsets = ring_offsets.data();
    in.ring = ring.data();
    in.points = points.data();
    in.n_points = static_cast<int>(points.size() / 6);
    in.faces = faces.data();  // used by a model with cues (pointer.cues = 1)
    in.n_faces = static_cast<int>(faces.size() / 3);
    return in;
  }
};

// "m<i>." built by appending (GCC 12 warns, falsely, of overlapping copies
// in "m" + std::to_string(i)).
std::string part_prefix(int i) {
  std::string p = "m";
  p += std::to_string(i);
  p += '.';
  return p;
}

GoldenPart golden_part(int i) {
  const std::string p = part_prefix(i);
  return {gf(p + "positions"), gf(p + "normals"), gf(p + "points"),
          gi(p + "ring_offsets"), gi(p + "ring"), gi(p + "faces")};
}

// Collects traced stages: rows appended per name.
struct Recorder {
  std::map<std::string, std::vector<float>> data;
  seamgen::TraceFn fn() {
    return [this](std::string_view name, const float* x, size_t rows, size_t cols) {
      auto& v = data[std::string(name)];
      v.insert(v.end(), x, x + rows * cols);
    };
  }
};

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(static_cast<double>(a[i]) - b[i]));
  return m;
}

std::shared_ptr<const Model> model_f32() {
  static auto m = Model::load(kDir + "model.sgw");
  return m;
}
std::shared_ptr<const Model> model_bf16() {
  static auto m = Model::load(kDir + "model_bf16.sgw");
  return m;
}

// Teacher-forced decoder over `tokens`: traces every step, returns the full
// unmasked logits [T, N + 2] and the masks.
struct Forced {
  Recorder rec;
  std::vector<float> logits, allowed;
};
Forced teacher_forced(Session& s, const std::vector<int>& tokens) {
  Forced f;
  const int C = s.n_vertices() + 2;
  std::vector<uint32_t> all(C);
  for (int u = 0; u < C; ++u) all[u] = u;
  std::vector<float> lg(C);
  s.set_trace(f.rec.fn());
  s.mask_reset();
  int in_tok = -1, in_pos = -1;
  for (size_t t = 0; t < tokens.size(); ++t) {
    const float* q = s.forward(in_tok, in_pos, static_cast<int>(t));
    s.logits(q, all.data(), lg.data(), C);
    f.logits.insert(f.logits.end(), lg.begin(), lg.end());
    std::vector<float> row(C, 0.0f);
    for (uint32_t id : s.mask_allowed()) row[id] = 1.0f;
    f.allowed.insert(f.allowed.end(), row.begin(), row.end());
    s.mask_push(tokens[t]);
    in_tok = tokens[t];
    in_pos = tokens[t] >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
  }
  s.set_trace(nullptr);
  return f;
}

const char* kEncoderStages[] = {"vert_fourier", "p", "h_fused", "point_tokens", "Z", "cand", "keys"};

}  // namespace

TEST_CASE("golden model loads with the expected config") {
  auto m = model_f32();
  const auto& c = m->config();
  CHECK(c.d == 32);
  CHECK(c.n_heads == 2);
  CHECK(c.n_dec_layers == 2);
  CHECK(c.t_max == 400);
  CHECK_FALSE(m->has_bf16_matrices());
  CHECK(model_bf16()->has_bf16_matrices());
  INFO(m->summary());
  CHECK(m->parameter_count() > 10000);
}

TEST_CASE("encoder stages match the golden vectors (f32, 1e-4)") {
  auto m = model_f32();
  Session s(*m);
  for (int i = 0; i < n_meshes(); ++i) {
    const GoldenPart g = golden_part(i);
    Recorder rec;
    s.set_trace(rec.fn());
    s.encode(g.input());
    s.set_trace(nullptr);
    const std::string p = part_prefix(i);
    std::vector<std::string> names(std::begin(kEncoderStages), std::end(kEncoderStages));
    for (size_t l = 0; l < m->config().sage_widths.size(); ++l) names.push_back(std::string("sage.").append(std::to_string(l)));
    for (int l = 0; l < m->config().n_vx_layers; ++l) names.push_back(std::string("vx.").append(std::to_string(l)));
    for (const std::string& n : names) {
      INFO("mesh " << i << " stage " << n);
      REQUIRE(rec.data.count(n));
      const double e = max_abs_diff(rec.data[n], gf(p + n));
      std::printf("[parity f32] mesh %d %-14s max|err| %.2e\n", i, n.c_str(), e);
      CHECK(e <= 1e-4);
    }
  }
}

TEST_CASE("decoder steps, logits and masks match the golden vectors (f32, 1e-4)") {
  auto m = model_f32();
  Session s(*m);
  for (int i = 0; i < n_meshes(); ++i) {
    const GoldenPart g = golden_part(i);
    const std::string p = part_prefix(i) + "greedy.";
    s.encode(g.input());
    Forced f = teacher_forced(s, gi(p + "tokens"));
    std::vector<std::string> names = {"input_embedding", "q"};
    for (int l = 0; l < m->config().n_dec_layers; ++l) names.push_back(std::string("dec.").append(std::to_string(l)));
    for (const std::string& n : names) {
      INFO("mesh " << i << " " << n);
      const double e = max_abs_diff(f.rec.data[n], gf(p + n));
      std::printf("[parity f32] mesh %d %-14s max|err| %.2e\n", i, n.c_str(), e);
      CHECK(e <= 1e-4);
    }
    const double e = max_abs_diff(f.logits, gf(p + "logits"));
    std::printf("[parity f32] mesh %d %-14s max|err| %.2e\n", i, "logits", e);
    CHECK(e <= 1e-4);
    CHECK(f.allowed == gf(p + "allowed"));
  }
}

TEST_CASE("greedy and sampled sequences are identical to the reference (f32)") {
  auto m = model_f32();
  Session s(*m);
  const auto seed = static_cast<uint64_t>(*golden().metadata().get_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    s.encode(golden_part(i).input());
    seamgen::DecodeOptions o;
    o.greedy = true;
    auto r = s.decode(o);
    CHECK(r.tokens == gi(part_prefix(i) + "greedy.tokens"));
    CHECK_FALSE(r.hit_t_max);
    o.greedy = false;
    o.seed = seed;
    o.temperature = temp;
    r = s.decode(o);
    CHECK(r.tokens == gi(part_prefix(i) + "sampled.tokens"));
  }
}

namespace {

// Mesh i of the goldens through a session: max |difference| of the pointer
// keys, decoder queries and logits (teacher-forced on the greedy tokens)
// from the f32 golden, and whether greedy and seeded decoding give the
// golden tokens.
struct GoldenDeviation {
  double keys, q, logits;
  bool greedy_same, sampled_same;
};
GoldenDeviation deviation_from_golden(Session& s, int i, uint64_t seed, double temp) {
  const GoldenPart g = golden_part(i);
  const std::string p = part_prefix(i);
  Recorder rec;
  s.set_trace(rec.fn());
  s.encode(g.input());
  s.set_trace(nullptr);
  GoldenDeviation d{};
  d.keys = max_abs_diff(rec.data["keys"], gf(p + "keys"));
  Forced f = teacher_forced(s, gi(p + "greedy.tokens"));
  d.q = max_abs_diff(f.rec.data["q"], gf(p + "greedy.q"));
  d.logits = max_abs_diff(f.logits, gf(p + "greedy.logits"));
  seamgen::DecodeOptions o;
  o.greedy = true;
  d.greedy_same = s.decode(o).tokens == gi(p + "greedy.tokens");
  o.greedy = false;
  o.seed = seed;
  o.temperature = temp;
  d.sampled_same = s.decode(o).tokens == gi(p + "sampled.tokens");
  return d;
}

}  // namespace

TEST_CASE("bf16 weights: deviation from the f32 golden and sequences") {
  // Both routes to bf16: the bf16 file, and f32 weights rounded at load.
  seamgen::ModelOptions round;
  round.matrices = seamgen::MatrixType::kBF16;
  auto rounded = Model::load(kDir + "model.sgw", round);
  const auto seed = static_cast<uint64_t>(*golden().metadata().get_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  for (auto m : {model_bf16(), rounded}) {
    Session s(*m);
    for (int i = 0; i < n_meshes(); ++i) {
      const GoldenDeviation d = deviation_from_golden(s, i, seed, temp);
      std::printf("[parity bf16 %s] mesh %d keys %.2e q %.2e logits %.2e greedy %s sampled %s\n",
                  m == rounded ? "rounded" : "file", i, d.keys, d.q, d.logits, d.greedy_same ? "same" : "DIFFERS",
                  d.sampled_same ? "same" : "DIFFERS");
      CHECK(d.logits < 0.1);  // bf16 has 8 mantissa bits; logits of this model are O(10)
      CHECK(d.greedy_same);
      CHECK(d.sampled_same);
    }
  }
}

TEST_CASE("bf16 encoder products (EncoderMath::kBF16): deviation from the f32 golden and sequences") {
  // The f32 and the bf16 file with ModelOptions::encoder_math = kBF16: the
  // encoder's GEMMs round activations (and f32 weights) to bf16. The decoder
  // is f32, so only the encoder's rounding shows.
  seamgen::ModelOptions mo;
  mo.encoder_math = seamgen::EncoderMath::kBF16;
  const auto seed = static_cast<uint64_t>(*golden().metadata().get_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  for (const char* file : {"model.sgw", "model_bf16.sgw"}) {
    auto m = Model::load(kDir + file, mo);
    REQUIRE(m->encoder_math() == seamgen::EncoderMath::kBF16);
    Session s(*m);
    for (int i = 0; i < n_meshes(); ++i) {
      const GoldenDeviation d = deviation_from_golden(s, i, seed, temp);
      const double ek = d.keys, el = d.logits;
      std::printf("[parity bf16 encoder %s] mesh %d keys %.2e logits %.2e greedy %s sampled %s\n", file, i, ek, el,
                  d.greedy_same ? "same" : "DIFFERS", d.sampled_same ? "same" : "DIFFERS");
      // Keys ~7e-3 and logits ~0.1 off (f32: 1e-4), so the sequences are
      // reported, not required (2026-12-14: model_bf16.sgw mesh 3 sampled
      // differs; EncoderMath::kBF16 is opt-in).
      CHECK(ek < 0.03);
      CHECK(el < 0.3);
    }
  }
}

namespace {

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Overwrites the i64 value of metadata `key` in a file image (checksum not
// updated: load with verify_checksum = false).
void patch_i64(std::vector<uint8_t>& bytes, const std::string& key, int64_t value) {
  std::vector<uint8_t> pat(8 + key.size());
  const uint64_t len = key.size();
  std::memcpy(pat.data(), &len, 8);
  std::memcpy(pat.data() + 8, key.data(), key.size());
  auto it = std::search(bytes.begin(), bytes.end(), pat.begin(), pat.end());
  REQUIRE(it != bytes.end());
  const size_t at = (it - bytes.begin()) + pat.size();
  uint32_t type;
  std::memcpy(&type, &bytes[at], 4);
  REQUIRE(type == 1);
  std::memcpy(&bytes[at + 4], &value, 8);
}

std::string load_error(const std::vector<uint8_t>& bytes) {
  seamgen::ModelOptions o;
  o.verify_checksum = false;
  try {
    Model::from_bytes(bytes.data(), bytes.size(), o, "bad.sgw");
  } catch (const seamgen::Error& e) {
    CHECK(e.code() == seamgen::ErrorCode::kFormat);
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("shape-check errors name the tensor, its shape and the expected shape") {
  const std::vector<uint8_t> good = read_bytes(kDir + "model.sgw");
  REQUIRE(good.size() > 1000);
  CHECK(load_error(good).empty());
  {
    auto b = good;
    patch_i64(b, "model.ffn_mult", 4);
    CHECK(load_error(b) == "bad.sgw: tensor pt_cross.ffn.fc1.weight has shape [64,32], expected [128,32]");
  }
  {
    auto b = good;
    patch_i64(b, "decoder.layers", 3);
    CHECK_THAT(load_error(b), Catch::Contains("dec.2.ln_self.weight"));
  }
  {
    auto b = good;
    patch_i64(b, "decoder.layers", 1);
    CHECK(load_error(b) ==
          "bad.sgw: tensor dec.1.ln_self.weight [32] is not part of the model the metadata describes");
  }
  {
    auto b = good;
    patch_i64(b, "vertex.d_p", 48);
    CHECK(load_error(b) == "bad.sgw: tensor vert_mlp1.weight has shape [32,14], expected [48,14]");
  }
  CHECK_THROWS_AS(Model::load(kDir + "does-not-exist.sgw"), seamgen::Error);
  CHECK_THROWS_WITH(Model::load(kDir + "golden.sgw"), Catch::Contains("seamgen-golden-v1"));
}

TEST_CASE("the embedded default model loads") {
  auto bytes = seamgen::default_model_bytes();
  CHECK(bytes.size() > 1000);
  INFO(seamgen::default_model_source());
  auto m = Model::default_model();
  REQUIRE(m);
  CHECK(m->config().d > 0);
  CHECK(Model::default_model() == m);  // loaded once
  CHECK(m->label() == std::string("embedded: ") + seamgen::default_model_source());
  CHECK(m->label() == seamgen::default_model_label());
}

namespace {

// The golden meshes as one InputMesh (mesh i's vertices offset), so each is a
// connected component; `first` receives the input vertex id of each mesh's 0.
seamgen::InputMesh golden_soup(int count, std::vector<int>* first = nullptr) {
  seamgen::InputMesh in;
  for (int i = 0; i < count; ++i) {
    const GoldenPart g = golden_part(i);
    const int base = static_cast<int>(in.positions.size());
    if (first) first->push_back(base);
    for (size_t v = 0; v < g.positions.size() / 3; ++v)
      in.positions.push_back({g.positions[3 * v] + 3.0 * i, g.positions[3 * v + 1], g.positions[3 * v + 2]});
    for (size_t f = 0; f < g.faces.size() / 3; ++f)
      in.add_face({base + g.faces[3 * f], base + g.faces[3 * f + 1], base + g.faces[3 * f + 2]});
  }
  return in;
}

std::vector<std::vector<int>> chain_verts(const std::vector<seamgen::Chain>& chains) {
  std::vector<std::vector<int>> out;
  for (const auto& c : chains) out.push_back(c.verts);
  return out;
}

}  // namespace

TEST_CASE("generate_seams on a whole mesh reproduces the reference's greedy chains") {
  auto m = model_f32();
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    seamgen::InputMesh in = golden_soup(1);
    if (i > 0) {  // mesh i alone
      in = seamgen::InputMesh{};
      const GoldenPart g = golden_part(i);
      for (size_t v = 0; v < g.positions.size() / 3; ++v)
        in.positions.push_back({g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]});
      for (size_t f = 0; f < g.faces.size() / 3; ++f)
        in.add_face({g.faces[3 * f], g.faces[3 * f + 1], g.faces[3 * f + 2]});
    }
    seamgen::RepairReport rep;
    const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, &rep);
    seamgen::GenerateOptions o;
    o.greedy = true;
    const auto r = seamgen::generate_seams(*m, mesh, o);
    REQUIRE(r.parts.size() == 1);
    // expected: golden greedy chains, input ids -> mesh ids
    auto expect = seamgen::chains_from_tokens(gi(part_prefix(i) + "greedy.tokens"));
    for (auto& c : expect)
      for (int& v : c.verts) v = mesh.input_to_vertex[v];
    CHECK(chain_verts(r.chains()) == chain_verts(expect));
    CHECK(seamgen::validate_tokens(mesh, [&] {
            std::vector<int> t;
            for (const auto& c : r.chains()) {
              for (int v : c.verts) t.push_back(v + seamgen::kVertexToken);
              t.push_back(seamgen::kEOC);
            }
            if (!t.empty()) t.back() = seamgen::kEOS;
            return t;
          }()) == "");
  }
}

TEST_CASE("generate_seams: results do not depend on the thread count") {
  auto m = model_f32();
  const seamgen::Mesh mesh = seamgen::build_mesh(golden_soup(n_meshes()), {}, nullptr);
  seamgen::GenerateOptions o;
  o.seed = 5;
  o.temperature = 1.0;  // high temperature: many different draws
  o.threads = 1;
  const auto a = seamgen::generate_seams(*m, mesh, o);
  REQUIRE(a.parts.size() == static_cast<size_t>(n_meshes()));
  o.threads = 3;
  const auto b = seamgen::generate_seams(*m, mesh, o);
  for (size_t c = 0; c < a.parts.size(); ++c) {
    CHECK(a.parts[c].tokens == b.parts[c].tokens);
    CHECK(a.parts[c].seed == seamgen::component_seed(5, static_cast<int>(c)));
  }
  CHECK(a.parts[0].seed == 5);
  CHECK(a.stats.steps == b.stats.steps);
  CHECK(chain_verts(seamgen::model_seams(mesh, kDir + "model.sgw", o)) == chain_verts(a.chains()));
  o.seed = 6;
  const auto c = seamgen::generate_seams(*m, mesh, o);
  bool any_diff = false;
  for (size_t k = 0; k < a.parts.size(); ++k) any_diff |= a.parts[k].tokens != c.parts[k].tokens;
  CHECK(any_diff);
}

TEST_CASE("generate_seams: best of K keeps the candidate with the lowest rank sum") {
  auto m = model_f32();
  const seamgen::Mesh mesh = seamgen::build_mesh(golden_soup(n_meshes()), {}, nullptr);
  seamgen::GenerateOptions o;
  o.seed = 5;
  o.temperature = 1.0;  // many different draws
  o.threads = 2;
  const auto one = seamgen::generate_seams(*m, mesh, o);
  // A score that ties every candidate: the first (the K = 1 result) is kept.
  o.candidates = 6;
  o.score = [](const seamgen::Mesh&, const std::vector<seamgen::Chain>&) { return std::vector<double>{1.0}; };
  const auto tie = seamgen::generate_seams(*m, mesh, o);
  REQUIRE(tie.parts.size() == one.parts.size());
  for (size_t c = 0; c < one.parts.size(); ++c) {
    CHECK(tie.parts[c].tokens == one.parts[c].tokens);
    CHECK(tie.parts[c].chosen == 0);
    REQUIRE(tie.parts[c].candidates.size() == 6);
    CHECK(tie.parts[c].candidates[0].seed == one.parts[c].seed);
    CHECK(tie.parts[c].candidates[3].seed == seamgen::candidate_seed(one.parts[c].seed, 3));
  }
  // Fewest seam edges, then fewest steps: the kept one is a minimum of the
  // first criterion, its tokens are the part's, and the ranks add up.
  o.score = [](const seamgen::Mesh& part, const std::vector<seamgen::Chain>& chains) {
    size_t verts = 0;
    for (const auto& c : chains) verts += c.verts.size();
    return std::vector<double>{static_cast<double>(seamgen::chain_edges(part, chains).size()),
                               static_cast<double>(verts)};
  };
  const auto best = seamgen::generate_seams(*m, mesh, o);
  int moved = 0;
  for (const auto& p : best.parts) {
    REQUIRE(p.candidates.size() == 6);
    double ranks = 0, lowest = 1e9;
    for (const auto& c : p.candidates) {
      ranks += c.rank_sum;
      lowest = std::min(lowest, c.rank_sum);
      REQUIRE(c.criteria.size() == 2);
      CHECK(c.criteria[0] == c.seam_edges);
    }
    CHECK(ranks == Approx(2 * 6 * 7 / 2.0));  // two criteria, ranks 1..6 each (ties share the mean)
    CHECK(p.candidates[p.chosen].rank_sum == lowest);
    for (int j = 0; j < p.chosen; ++j) CHECK(p.candidates[j].rank_sum > lowest);  // the lower j on a tie
    CHECK(static_cast<int>(p.tokens.size()) == p.candidates[p.chosen].steps);
    moved += p.chosen != 0;
  }
  CHECK(moved > 0);
  // The same with one thread.
  o.threads = 1;
  const auto serial = seamgen::generate_seams(*m, mesh, o);
  for (size_t c = 0; c < best.parts.size(); ++c) CHECK(serial.parts[c].tokens == best.parts[c].tokens);
  // Bad options.
  o.greedy = true;
  CHECK_THROWS_AS(seamgen::generate_seams(*m, mesh, o), seamgen::Error);
  o.greedy = false;
  o.candidates = seamgen::kMaxCandidates + 1;
  CHECK_THROWS_AS(seamgen::generate_seams(*m, mesh, o), seamgen::Error);
  o.candidates = 2;
  o.score = nullptr;
  CHECK_THROWS_AS(seamgen::generate_seams(*m, mesh, o), seamgen::Error);
}

TEST_CASE("t_max caps generation and is reported") {
  auto m = model_f32();
  Session s(*m, 8);
  s.encode(golden_part(0).input());
  seamgen::DecodeOptions o;
  o.greedy = true;
  o.t_max = 5;
  auto r = s.decode(o);
  CHECK(r.tokens.size() == 5);
  CHECK(r.hit_t_max);
  o.t_max = 9;
  CHECK_THROWS_AS(s.decode(o), seamgen::Error);
}

TEST_CASE("draw rule and chains from tokens") {
  const float lg[3] = {1.0f, 3.0f, 3.0f};
  CHECK(seamgen::argmax_first(lg, 3) == 1);
  CHECK(seamgen::draw_categorical(lg, 3, 1.0, 0.0) == 0);
  CHECK(seamgen::draw_categorical(lg, 3, 1.0, 0.999999) == 2);
  CHECK(seamgen::draw_categorical(lg, 3, 0.01, 0.4) == 1);
  const auto ch = seamgen::chains_from_tokens({2, 3, 4, 2, 0, 5, 0, 6, 7, 1, 8, 9});
  REQUIRE(ch.size() == 2);
  CHECK(ch[0].verts == std::vector<int>{0, 1, 2, 0});
  CHECK(ch[0].loop);
  CHECK(ch[1].verts == std::vector<int>{4, 5});
  CHECK_FALSE(ch[1].loop);
}

TEST_CASE("a decode step allocates nothing") {
  auto m = model_f32();
  Session s(*m);
  s.encode(golden_part(1).input());
  s.encode(golden_part(0).input());  // a smaller part after a larger one: buffers reused
  s.mask_reset();
  std::vector<float> lg(s.n_vertices() + 2);
  seamgen::Pcg32 rng(3, 0xDEC0DE);
  const long before = g_allocations.load();
  int in_tok = -1, in_pos = -1, steps = 0;
  for (int t = 0; t < 400; ++t, ++steps) {
    const float* q = s.forward(in_tok, in_pos, t);
    auto ids = s.mask_allowed();
    s.logits(q, ids.data(), lg.data(), ids.size());
    const int tok = static_cast<int>(ids[seamgen::draw_categorical(lg.data(), ids.size(), 2.0, rng.next_double())]);
    s.mask_push(tok);
    if (tok == seamgen::kEOS) break;
    in_tok = tok;
    in_pos = tok >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
  }
  CHECK(steps > 3);
  CHECK(g_allocations.load() == before);
}

TEST_CASE("part features: normalisation, normals and surface points match the trainer") {
  // Golden inputs are already unit-box normalised (trainer normalize_unit_box)
  // with points from dataset.sample_surface_pcg; re-deriving them from a
  // shifted, scaled copy must land on the same values.
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    const GoldenPart g = golden_part(i);
    seamgen::InputMesh in;
    for (size_t v = 0; v < g.positions.size() / 3; ++v)
      in.positions.push_back({3.5 * g.positions[3 * v] + 10, 3.5 * g.positions[3 * v + 1] - 2,
                              3.5 * g.positions[3 * v + 2] + 0.25});
    for (size_t f = 0; f < g.faces.size() / 3; ++f) in.add_face({g.faces[3 * f], g.faces[3 * f + 1], g.faces[3 * f + 2]});
    const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, nullptr);
    REQUIRE(mesh.num_vertices() == g.positions.size() / 3);
    const auto f = seamgen::part_features(mesh, model_f32()->config().n_points, 7);  // golden.point_seed
    double ep = 0, en = 0;
    for (size_t v = 0; v < mesh.num_vertices(); ++v) {
      const int src = mesh.vertex_input[v];
      for (int k = 0; k < 3; ++k) {
        ep = std::max(ep, std::fabs(double(f.positions[3 * v + k]) - g.positions[3 * src + k]));
        en = std::max(en, std::fabs(double(f.normals[3 * v + k]) - g.normals[3 * src + k]));
      }
    }
    std::vector<float> pts = g.points;
    std::printf("[features] mesh %d positions %.1e normals %.1e points %.1e\n", i, ep, en, max_abs_diff(f.points, pts));
    CHECK(ep < 1e-5);
    CHECK(en < 1e-5);
    CHECK(max_abs_diff(f.points, pts) < 1e-5);
  }
}

// The embedded default model's prepacked entries (none: the test fails).
std::vector<seamgen::weights::PrepackedView> embedded_prepacked_views(uint32_t checksum) {
  const auto packed = seamgen::default_model_packed_bytes();
  auto views = seamgen::weights::parse_prepacked(packed.data(), packed.size(), checksum);
  REQUIRE(!views.empty());
  return views;
}

TEST_CASE("the embedded model's prepacked entries a process reads are marked and lie together",
          "[engine][prepacked]") {
  namespace wf = seamgen::weights;
  const auto bytes = seamgen::default_model_bytes();
  auto f = wf::WeightsFile::from_bytes(bytes.data(), bytes.size());
  REQUIRE(f.ok());
  const auto packed = seamgen::default_model_packed_bytes();
  const auto views = embedded_prepacked_views(f->checksum());
  // A decoder step multiplies by the bf16 panels of its layers' matrices
  // (not the cross-attention keys and values, made once per part) and of
  // the cue query; every other product reads pairs (vdpbf16ps) or f32
  // panels (without it): those are marked for the CPU kind they serve.
  auto step = [](std::string_view n) {
    return (n.rfind("dec.", 0) == 0 && n.find(".cross_attn.kv.") == std::string_view::npos) ||
           n == "cue_q.weight";
  };
  size_t marked = 0;
  for (const wf::PrepackedView& v : views) {
    INFO(std::string(v.name) << " layout " << v.layout << " reads " << v.reads);
    const uint32_t want = v.layout == 1 ? (step(v.name) ? wf::kReadsWithDot | wf::kReadsWithoutDot : 0u)
                          : step(v.name) ? 0u
                          : v.layout == 2 ? wf::kReadsWithDot
                                          : wf::kReadsWithoutDot;
    CHECK(v.reads == want);
    marked += v.reads != 0;
  }
  CHECK(marked >= 40);
  for (const uint32_t mask : {wf::kReadsWithDot, wf::kReadsWithoutDot}) {
    INFO("mask " << mask);
    const auto [lo, hi] = wf::prepacked_read_range(packed.data(), packed.size(), f->checksum(), mask);
    REQUIRE(lo < hi);
    REQUIRE(hi <= packed.size());
    // Every marked entry inside [lo, hi), and nothing else in it but the
    // 64-byte alignment between entries.
    size_t inside = 0;
    for (const wf::PrepackedView& v : views) {
      const auto a = static_cast<size_t>(static_cast<const uint8_t*>(v.data) - packed.data());
      if (v.reads & mask) {
        CHECK(a >= lo);
        CHECK(a + v.nbytes <= hi);
        inside += v.nbytes;
      } else {
        CHECK((a + v.nbytes <= lo || a >= hi));
      }
    }
    CHECK(hi - lo - inside < 64 * views.size());
  }
  // The range of the CPU this runs on, as the CLI asks for it.
  // It ends with the marked entries, and starts with them or, where the
  // weights file lies just before the packed layouts (as the build puts
  // it), with the file.
  const auto here = seamgen::default_model_read_bytes();
  const uint32_t mask = seamgen::kernels::bf16_gemm_reads_pairs() ? wf::kReadsWithDot : wf::kReadsWithoutDot;
  const auto [lo, hi] = wf::prepacked_read_range(packed.data(), packed.size(), f->checksum(), mask);
  CHECK(here.data() + here.size() == packed.data() + hi);
  const uint8_t* file_end = bytes.data() + bytes.size();
  if (packed.data() >= file_end && packed.data() - file_end < 64) {
    CHECK(here.data() == bytes.data());
  } else {
    CHECK(here.data() == packed.data() + lo);
  }
  CHECK(here.size() > packed.size() / 5);
  // Another file's checksum: nothing.
  CHECK(wf::prepacked_read_range(packed.data(), packed.size(), f->checksum() ^ 1u, 3).second == 0);
}

TEST_CASE("the embedded model's prepacked layouts equal what pack() makes, and a foreign blob is ignored",
          "[engine][prepacked]") {
  namespace wf = seamgen::weights;
  namespace k = seamgen::kernels;
  const auto bytes = seamgen::default_model_bytes();
  auto f = wf::WeightsFile::from_bytes(bytes.data(), bytes.size());
  REQUIRE(f.ok());
  const auto packed = seamgen::default_model_packed_bytes();
  const auto views = embedded_prepacked_views(f->checksum());
  size_t f32_layouts = 0, pair_layouts = 0;
  for (const wf::PrepackedView& v : views) {
    INFO(std::string(v.name) << " layout " << v.layout);
    const wf::TensorView* t = f->find_tensor(v.name);
    REQUIRE(t != nullptr);
    REQUIRE(t->shape.size() == 2);
    REQUIRE(static_cast<uint64_t>(t->shape[0]) == v.n);
    REQUIRE(static_cast<uint64_t>(t->shape[1]) == v.k);
    const bool b16 = t->dtype == wf::DType::bf16;
    const k::PackedMatrix P = b16 ? k::PackedMatrix::pack_lazy(static_cast<const k::bf16*>(t->data), v.n, v.k)
                                  : k::PackedMatrix::pack_lazy(static_cast<const float*>(t->data), v.n, v.k);
    const void* want = v.layout == 0   ? static_cast<const void*>(P.f32())
                       : v.layout == 1 ? static_cast<const void*>(P.b16())
                                       : static_cast<const void*>(P.pairs());
    REQUIRE(want != nullptr);
    CHECK(std::memcmp(v.data, want, v.nbytes) == 0);
    f32_layouts += v.layout == 0;
    pair_layouts += v.layout == 2;
  }
  CHECK(f32_layouts >= 10);
  CHECK(pair_layouts >= 10);  // the encoder's bf16 products read them where the CPU has AVX512-BF16
  // Made from another file (another checksum), cut short, or misaligned: not used.
  CHECK(wf::parse_prepacked(packed.data(), packed.size(), f->checksum() ^ 1u).empty());
  CHECK(wf::parse_prepacked(packed.data(), 100, f->checksum()).empty());
  std::vector<uint8_t> copy(packed.begin(), packed.end());
  copy.insert(copy.begin(), 1, 0);
  CHECK(wf::parse_prepacked(copy.data() + 1, packed.size(), f->checksum()).empty() ==
        (reinterpret_cast<uintptr_t>(copy.data() + 1) % 64 != 0));
}
