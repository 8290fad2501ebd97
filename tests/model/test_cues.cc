// The pointer's cue bonus (models with pointer.cues = 1, trainer/cues.py)
// against the trainer: tests/data/golden/cues_model.sgw (preset tinyc) and
// cues_golden.sgw, written by
//   /usr/bin/python3 -m trainer.golden --preset tinyc --prefix cues_ -o tests/data/golden --meshes 4
// (a tinyc model trained 300 steps on synthetic parts). Per step of the teacher-forced greedy and
// sampled sequences: the allowed list, the 16 features of every candidate
// (1e-6), the bonus and the logits (1e-4); then the decoded sequences, the
// features on hand-made boxes with known dihedral angles, load errors of
// malformed cue models, and that a cue decode step allocates nothing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"
#include "model/generate.h"
#include "mesh/mesh.h"
#include "model/model.h"
#include "model/rng.h"
#include "seams/seams.h"
#include "seamgen/weights.h"

#include "golden_tensors.h"
#include "lanes_check.h"

// Counts heap allocations, to check that a decode step allocates nothing.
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
using seamgen::kCueFeatures;
using seamgen::Model;
using seamgen::Session;

const std::string kDir = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/golden/";

// The cue goldens: cues_golden.sgw (preset tinyc) and vcues_golden.sgw
// (tinycv: the same plus vertex crease features), each opened once.
const char* const kCueGolden = "cues_golden.sgw";
const char* const kVertexCueGolden = "vcues_golden.sgw";

const wf::WeightsFile& golden(const std::string& file = kCueGolden) {
  static std::map<std::string, wf::WeightsFile> files;
  auto it = files.find(file);
  if (it == files.end()) {
    auto r = wf::WeightsFile::open(kDir + file);
    if (!r.ok()) FAIL(r.status().message());
    it = files.emplace(file, std::move(*r)).first;
  }
  return it->second;
}

std::vector<float> gf(const std::string& name, const std::string& file = kCueGolden) {
  return golden_tensors::f32(golden(file), name);
}

std::vector<int> gi(const std::string& name, const std::string& file = kCueGolden) {
  return golden_tensors::i32(golden(file), name);
}

int n_meshes(const std::string& file = kCueGolden) {
  return static_cast<int>(*golden(file).metadata().get_i64("golden.meshes"));
}

std::string prefix(int i) {
  std::string s = "m";
  s += std::to_string(i);
  s += ".";
  return s;
}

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
    in.faces = faces.data();
    in.n_faces = static_cast<int>(faces.size() / 3);
    return in;
  }
};

GoldenPart golden_part(int i, const std::string& file = kCueGolden) {
  const std::string p = prefix(i);
  return {gf(p + "positions", file), gf(p + "normals", file), gf(p + "points", file),
          gi(p + "ring_offsets", file), gi(p + "ring", file), gi(p + "faces", file)};
}

std::shared_ptr<const Model> cue_model() {
  static auto m = Model::load(kDir + "cues_model.sgw");
  return m;
}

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

// Renames a tensor in the table (same length, so the file stays well formed).
void rename_tensor(std::vector<uint8_t>& bytes, const std::string& from, const std::string& to) {
  REQUIRE(from.size() == to.size());
  std::vector<uint8_t> pat(8 + from.size());
  const uint64_t len = from.size();
  std::memcpy(pat.data(), &len, 8);
  std::memcpy(pat.data() + 8, from.data(), from.size());
  auto it = std::search(bytes.begin(), bytes.end(), pat.begin(), pat.end());
  REQUIRE(it != bytes.end());
  std::memcpy(&*(it + 8), to.data(), to.size());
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

struct Worst {
  double features = 0, bonus = 0, logits = 0;
};

// Teacher-forced `tokens` on an encoded Session: per step the allowed list
// equals the golden candidates, and features / bonus / logits match.
Worst check_teacher_forced(Session& s, const std::string& p, const std::string& file = kCueGolden) {
  const std::vector<int> tokens = gi(p + "tokens", file);
  const std::vector<int> gt = gi(p + "cue.t", file), gc = gi(p + "cue.cand", file);
  const std::vector<float> gfeat = gf(p + "cue.features", file), gbonus = gf(p + "cue.bonus", file),
                           glog = gf(p + "cue.logits", file);
  REQUIRE(gfeat.size() == gt.size() * kCueFeatures);
  Worst w;
  std::vector<float> feats((s.n_vertices() + 2) * kCueFeatures), bonus(s.n_vertices() + 2),
      lg(s.n_vertices() + 2);
  s.mask_reset();
  size_t at = 0;
  int in_tok = -1, in_pos = -1;
  for (size_t t = 0; t < tokens.size(); ++t) {
    INFO(p << " step " << t);
    const float* q = s.forward(in_tok, in_pos, static_cast<int>(t));
    const auto ids = s.mask_allowed();
    size_t k = 0;
    while (at + k < gt.size() && gt[at + k] == static_cast<int>(t)) ++k;
    REQUIRE(ids.size() == k);
    for (size_t j = 0; j < k; ++j) REQUIRE(static_cast<int>(ids[j]) == gc[at + j]);
    s.cue_features(ids, feats.data());
    s.cue_bonus(q, ids, bonus.data());
    s.step_logits(q, ids, lg.data());
    for (size_t j = 0; j < k; ++j) {
      for (int c = 0; c < kCueFeatures; ++c) {
        const double e = std::fabs(double(feats[j * kCueFeatures + c]) - gfeat[(at + j) * kCueFeatures + c]);
        if (e > 1e-6) INFO("candidate " << ids[j] << " feature " << c << " engine " << feats[j * kCueFeatures + c]
                                       << " reference " << gfeat[(at + j) * kCueFeatures + c]);
        CHECK(e <= 1e-6);
        w.features = std::max(w.features, e);
      }
      w.bonus = std::max(w.bonus, std::fabs(double(bonus[j]) - gbonus[at + j]));
      w.logits = std::max(w.logits, std::fabs(double(lg[j]) - glog[at + j]));
    }
    at += k;
    s.mask_push(tokens[t]);
    in_tok = tokens[t];
    in_pos = tokens[t] >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
  }
  CHECK(at == gt.size());
  return w;
}

}  // namespace

TEST_CASE("cue model: config and tensors load") {
  auto m = cue_model();
  const auto& c = m->config();
  CHECK(c.cues == 1);
  CHECK(c.cue_features == 16);
  CHECK(c.cue_hidden == 8);
  CHECK(c.cue_dim == 4);
  CHECK(m->weights().cue_mlp1.out == 8);
  CHECK(m->weights().cue_mlp1.in == 16);
  CHECK(m->weights().cue_mlp2.out == 4);
  CHECK(m->weights().cue_q.in == c.d);
  CHECK_THAT(m->summary(), Catch::Contains("cues=8x4"));
  // the v1 parity model has none
  auto v1 = Model::load(kDir + "model.sgw");
  CHECK(v1->config().cues == 0);
  CHECK(v1->weights().cue_q.packed == nullptr);
}

TEST_CASE("cue features, bonus and logits of every allowed candidate match the golden vectors") {
  auto m = cue_model();
  Session s(*m);
  Worst all;
  size_t pairs = 0;
  for (int i = 0; i < n_meshes(); ++i) {
    const GoldenPart g = golden_part(i);
    s.encode(g.input());
    for (const char* seq : {"greedy.", "sampled."}) {
      const std::string p = prefix(i) + seq;
      const Worst w = check_teacher_forced(s, p);
      pairs += gi(p + "cue.t").size();
      std::printf("[cues] mesh %d %-8s features %.1e bonus %.1e logits %.1e\n", i, seq, w.features, w.bonus,
                  w.logits);
      CHECK(w.features <= 1e-6);
      CHECK(w.bonus <= 1e-4);
      CHECK(w.logits <= 1e-4);
      all.features = std::max(all.features, w.features);
      all.bonus = std::max(all.bonus, w.bonus);
      all.logits = std::max(all.logits, w.logits);
    }
  }
  std::printf("[cues] %zu candidate pairs: max |err| features %.1e bonus %.1e logits %.1e\n", pairs, all.features,
              all.bonus, all.logits);
  CHECK(pairs > 500);
}

TEST_CASE("cue model: greedy and sampled sequences are identical to the reference") {
  auto m = cue_model();
  Session s(*m);
  const auto seed = static_cast<uint64_t>(*golden().metadata().get_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    s.encode(golden_part(i).input());
    seamgen::DecodeOptions o;
    o.greedy = true;
    auto r = s.decode(o);
    CHECK(r.tokens == gi(prefix(i) + "greedy.tokens"));
    CHECK_FALSE(r.hit_t_max);
    o.greedy = false;
    o.seed = seed;
    o.temperature = temp;
    r = s.decode(o);
    CHECK(r.tokens == gi(prefix(i) + "sampled.tokens"));
  }
}

TEST_CASE("cue model: sequences decoded side by side equal each decoded alone (per-lane cue state)") {
  auto m = cue_model();
  Session alone(*m), lanes(*m, 0, 8);
  int unique = 0;
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    alone.encode(golden_part(i).input());
    lanes.encode(golden_part(i).input());
    unique += seamgen_test::check_lanes_equal_alone(alone, lanes);
  }
  CHECK(unique > 0);
}

TEST_CASE("cue model: samples side by side share rows while they agree (per-group cue state)") {
  auto m = cue_model();
  Session alone(*m), lanes(*m, 0, 8);
  seamgen_test::SharedLanes seen;
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    alone.encode(golden_part(i).input());
    lanes.encode(golden_part(i).input());
    seamgen_test::check_shared_samples(alone, lanes, 0.1, seen);
    seamgen_test::check_shared_samples(alone, lanes, 1.0, seen);
  }
  INFO(seen.rows << " rows for " << seen.lane_steps << " lane steps");
  CHECK(seen.split > 0);
  CHECK(seen.rows < seen.lane_steps);
}

TEST_CASE("vertex crease features: encoder stages, cue logits and sequences match the golden vectors") {
  // tests/data/golden/vcues_model.sgw and vcues_golden.sgw, written by
  //   /usr/bin/python3 -m trainer.golden --preset tinycv --prefix vcues_ -o tests/data/golden --meshes 3
  const std::string file = kVertexCueGolden;
  auto m = Model::load(kDir + "vcues_model.sgw");
  const auto& c = m->config();
  REQUIRE(c.vert_cues == 1);
  CHECK(m->weights().vert_mlp1.in == 2 * c.fourier_v + 6 + seamgen::kVertexCueFeatures);
  CHECK_THAT(m->summary(), Catch::Contains("vertex-cues"));
  CHECK(cue_model()->config().vert_cues == 0);
  Session s(*m);
  const auto seed = static_cast<uint64_t>(*golden(file).metadata().get_i64("golden.decode_seed"));
  const double temp = *golden(file).metadata().get_f64("golden.temperature");
  for (int i = 0; i < n_meshes(file); ++i) {
    INFO("mesh " << i);
    std::map<std::string, std::vector<float>> rec;
    s.set_trace([&rec](std::string_view name, const float* x, size_t rows, size_t cols) {
      rec[std::string(name)].assign(x, x + rows * cols);
    });
    const GoldenPart g = golden_part(i, file);
    s.encode(g.input());
    s.set_trace(nullptr);
    for (const char* stage : {"vert_fourier", "p", "h_fused", "Z", "cand", "keys"}) {
      INFO("stage " << stage);
      const std::vector<float> want = gf(prefix(i) + stage, file);
      REQUIRE(rec[stage].size() == want.size());
      double e = 0;
      for (size_t j = 0; j < want.size(); ++j) e = std::max(e, std::fabs(double(rec[stage][j]) - want[j]));
      std::printf("[vertex cues] mesh %d %-13s max|err| %.2e\n", i, stage, e);
      CHECK(e <= 1e-4);
    }
    // the crease columns themselves: the last kVertexCueFeatures of each row
    const size_t w = 2 * c.fourier_v + 6 + seamgen::kVertexCueFeatures;
    const std::vector<float> want = gf(prefix(i) + "vert_fourier", file);
    double crease = 0, any = 0;
    for (size_t r = 0; r * w < want.size(); ++r)
      for (size_t j = w - seamgen::kVertexCueFeatures; j < w; ++j) {
        crease = std::max(crease, std::fabs(double(rec["vert_fourier"][r * w + j]) - want[r * w + j]));
        any = std::max(any, std::fabs(double(want[r * w + j])));
      }
    CHECK(crease <= 1e-6);
    CHECK(any > 0.1);  // the synthetic parts have creases
    for (const char* seq : {"greedy.", "sampled."}) {
      const Worst wt = check_teacher_forced(s, prefix(i) + seq, file);
      CHECK(wt.logits <= 1e-4);
    }
    seamgen::DecodeOptions o;
    o.greedy = true;
    CHECK(s.decode(o).tokens == gi(prefix(i) + "greedy.tokens", file));
    o.greedy = false;
    o.seed = seed;
    o.temperature = temp;
    CHECK(s.decode(o).tokens == gi(prefix(i) + "sampled.tokens", file));
  }
}

TEST_CASE("vertex crease features: load errors name the key") {
  auto bytes = read_bytes(kDir + "vcues_model.sgw");
  auto bad = bytes;
  patch_i64(bad, "vertex.cues", 2);
  CHECK_THAT(load_error(bad), Catch::Contains("vertex.cues = 2 is not supported"));
  bad = bytes;
  patch_i64(bad, "vertex.cue_features", 5);
  CHECK_THAT(load_error(bad), Catch::Contains("vertex.cue_features = 5"));
  bad = bytes;
  patch_i64(bad, "vertex.cues", 0);  // then vert_mlp1 is 4 columns too wide
  CHECK_THAT(load_error(bad), Catch::Contains("vert_mlp1.weight has shape"));
}

TEST_CASE("cue model: the bonus changes the decoded sequence") {
  // Guards the golden itself: with the bonus left out the greedy sequences
  // differ, so the sequence checks above do test the bonus.
  auto m = cue_model();
  Session s(*m);
  int differ = 0;
  for (int i = 0; i < n_meshes(); ++i) {
    s.encode(golden_part(i).input());
    std::vector<float> lg(s.n_vertices() + 2);
    std::vector<int> tokens;
    s.mask_reset();
    int in_tok = -1, in_pos = -1;
    for (int t = 0; t < 400; ++t) {
      const float* q = s.forward(in_tok, in_pos, t);
      const auto ids = s.mask_allowed();
      s.logits(q, ids.data(), lg.data(), ids.size());  // pointer only
      const int tok = static_cast<int>(ids[seamgen::argmax_first(lg.data(), ids.size())]);
      tokens.push_back(tok);
      s.mask_push(tok);
      if (tok == seamgen::kEOS) break;
      in_tok = tok;
      in_pos = tok >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
    }
    differ += tokens != gi(prefix(i) + "greedy.tokens");
  }
  CHECK(differ > 0);
}

TEST_CASE("cue model: bf16 matrices stay close and decode the same greedy sequences") {
  seamgen::ModelOptions round;
  round.matrices = seamgen::MatrixType::kBF16;
  auto m = Model::load(kDir + "cues_model.sgw", round);
  REQUIRE(m->has_bf16_matrices());
  Session s(*m);
  int same = 0;
  double worst = 0;
  for (int i = 0; i < n_meshes(); ++i) {
    s.encode(golden_part(i).input());
    const std::string p = prefix(i) + "greedy.";
    const std::vector<int> tokens = gi(p + "tokens");
    const std::vector<float> glog = gf(p + "cue.logits");
    std::vector<float> lg(s.n_vertices() + 2);
    s.mask_reset();
    size_t at = 0;
    int in_tok = -1, in_pos = -1;
    for (size_t t = 0; t < tokens.size(); ++t) {
      const float* q = s.forward(in_tok, in_pos, static_cast<int>(t));
      const auto ids = s.mask_allowed();
      s.step_logits(q, ids, lg.data());
      for (size_t j = 0; j < ids.size(); ++j) worst = std::max(worst, std::fabs(double(lg[j]) - glog[at + j]));
      at += ids.size();
      s.mask_push(tokens[t]);
      in_tok = tokens[t];
      in_pos = tokens[t] >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
    }
    seamgen::DecodeOptions o;
    o.greedy = true;
    same += s.decode(o).tokens == tokens;
  }
  std::printf("[cues bf16] max |logit - f32 golden| %.2e, greedy same on %d of %d meshes\n", worst, same,
              n_meshes());
  CHECK(worst < 0.5);  // bf16: 8 mantissa bits; these logits are O(10..100)
  CHECK(same == n_meshes());
}

namespace {

// A box [-1, 1]^3 of 12 outward (or inward) triangles, vertex v = x + 2 y + 4 z
// (bits), each square split along its (0,0)-(1,1) diagonal; `open_top` drops
// the z = +1 square. The 1-ring in ascending order.
struct Box {
  std::vector<float> positions, normals, points;
  std::vector<int> faces, ring_offsets, ring;
  seamgen::PartInput input(int n_points) {
    points.assign(6 * n_points, 0.0f);
    for (int i = 0; i < n_points; ++i) {
      points[6 * i] = std::sin(1.0f * i);
      points[6 * i + 5] = 1.0f;
    }
    seamgen::PartInput in;
    in.n_vertices = 8;
    in.positions = positions.data();
    in.normals = normals.data();
    in.ring_offsets = ring_offsets.data();
    in.ring = ring.data();
    in.points = points.data();
    in.n_points = n_points;
    in.faces = faces.data();
    in.n_faces = static_cast<int>(faces.size() / 3);
    return in;
  }
};

Box make_box(bool inward, bool open_top) {
  Box b;
  for (int v = 0; v < 8; ++v)
    for (int k = 0; k < 3; ++k) {
      b.positions.push_back((v >> k) & 1 ? 1.0f : -1.0f);
      b.normals.push_back(b.positions.back() / std::sqrt(3.0f));
    }
  auto P = [&](int v, int k) { return static_cast<double>(b.positions[3 * v + k]); };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      if (open_top && axis == 2 && side == 1) continue;
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      auto vert = [&](int i, int j) { return (side << axis) | (i << a1) | (j << a2); };
      const int tri[2][3] = {{vert(0, 0), vert(1, 0), vert(1, 1)}, {vert(0, 0), vert(1, 1), vert(0, 1)}};
      for (const auto& t : tri) {
        double u[3], w[3], cr[3], cen[3];
        for (int k = 0; k < 3; ++k) {
          u[k] = P(t[1], k) - P(t[0], k);
          w[k] = P(t[2], k) - P(t[0], k);
          cen[k] = P(t[0], k) + P(t[1], k) + P(t[2], k);
        }
        cr[0] = u[1] * w[2] - u[2] * w[1];
        cr[1] = u[2] * w[0] - u[0] * w[2];
        cr[2] = u[0] * w[1] - u[1] * w[0];
        const bool out = cr[0] * cen[0] + cr[1] * cen[1] + cr[2] * cen[2] > 0;
        if (out != inward) b.faces.insert(b.faces.end(), {t[0], t[1], t[2]});
        else b.faces.insert(b.faces.end(), {t[0], t[2], t[1]});
      }
    }
  std::vector<std::set<int>> nb(8);
  for (size_t f = 0; f < b.faces.size(); f += 3)
    for (int j = 0; j < 3; ++j) {
      nb[b.faces[f + j]].insert(b.faces[f + (j + 1) % 3]);
      nb[b.faces[f + (j + 1) % 3]].insert(b.faces[f + j]);
    }
  b.ring_offsets.push_back(0);
  for (const auto& s : nb) {
    b.ring.insert(b.ring.end(), s.begin(), s.end());
    b.ring_offsets.push_back(static_cast<int>(b.ring.size()));
  }
  return b;
}

// Features of the allowed candidate `id` at the Session's current state.
std::vector<float> features_of(Session& s, uint32_t id) {
  const auto ids = s.mask_allowed();
  std::vector<float> f(ids.size() * kCueFeatures);
  s.cue_features(ids, f.data());
  for (size_t j = 0; j < ids.size(); ++j)
    if (ids[j] == id) return std::vector<float>(f.begin() + j * kCueFeatures, f.begin() + (j + 1) * kCueFeatures);
  FAIL("candidate " << id << " is not allowed");
  return {};
}

std::vector<float> row(std::initializer_list<std::pair<int, float>> set) {
  std::vector<float> f(kCueFeatures, 0.0f);
  for (auto [c, v] : set) f[c] = v;
  return f;
}

void check_row(const std::vector<float>& got, const std::vector<float>& want) {
  REQUIRE(got.size() == want.size());
  for (int c = 0; c < kCueFeatures; ++c) {
    INFO("feature " << c);
    CHECK(got[c] == Approx(want[c]).margin(1e-6));
  }
}

constexpr int V = seamgen::kVertexToken;

}  // namespace

TEST_CASE("cue features on a closed box: right-angle edges, diagonals, turns and the remaining sharp work") {
  auto m = cue_model();
  Session s(*m);
  Box b = make_box(false, false);
  s.encode(b.input(m->config().n_points));
  // chain start: every vertex has 3 box edges (90 deg: theta/pi 0.5, sharp 1)
  // and its square diagonals (0 deg); S_total = 12
  check_row(features_of(s, seamgen::kEOS), row({{3, 1}, {15, 1}}));
  check_row(features_of(s, V + 5), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {14, 0.75f}, {15, 1}}));
  s.mask_push(V + 0);
  // from 0: box edge to 1 (convex: sign +1), diagonal to 3
  check_row(features_of(s, V + 1), row({{1, 1}, {4, 0.5f}, {5, 0.5f}, {9, 1}, {10, 0.5f}, {11, 0.75f},
                                        {14, 0.75f}, {15, 1}}));
  check_row(features_of(s, V + 3), row({{1, 1}, {10, 0.5f}, {11, 0.75f}, {14, 0.75f}, {15, 1}}));
  s.mask_push(V + 3);  // 0 -> 3, a diagonal: no sharp work done
  const float r2 = static_cast<float>(-1.0 / std::sqrt(2.0));
  // 3 -> 1 turns by 135 degrees (cos -1/sqrt 2); 3 -> 7 by 90
  check_row(features_of(s, V + 1), row({{1, 1}, {4, 0.5f}, {5, 0.5f}, {7, 1}, {8, r2}, {9, 1}, {10, 0.5f},
                                        {11, 0.75f}, {14, 0.75f}, {15, 1}}));
  check_row(features_of(s, V + 7), row({{1, 1}, {4, 0.5f}, {5, 0.5f}, {7, 1}, {9, 1}, {10, 0.5f},
                                        {11, 0.75f}, {14, 0.75f}, {15, 1}}));
  check_row(features_of(s, seamgen::kEOC), row({{2, 1}, {10, 0.5f}, {11, 0.75f}, {13, 1}, {14, 0.75f}, {15, 1}}));
  s.mask_push(V + 1);  // 3 -> 1, a box edge: sharp work 1 of 12 done
  check_row(features_of(s, seamgen::kEOS), row({{3, 1}, {10, 0.5f}, {11, 0.75f}, {13, 1}, {14, 0.5f},
                                               {15, 11.0f / 12}}));
  s.mask_push(seamgen::kEOC);
  check_row(features_of(s, V + 3), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {13, 1}, {14, 0.5f}, {15, 11.0f / 12}}));
  check_row(features_of(s, V + 0), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {13, 1}, {14, 0.75f}, {15, 11.0f / 12}}));
  check_row(features_of(s, V + 6), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {14, 0.75f}, {15, 11.0f / 12}}));
  // a new sequence starts from the static tables again
  s.mask_reset();
  check_row(features_of(s, V + 1), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {14, 0.75f}, {15, 1}}));
}

TEST_CASE("cue features: an inside-out box is concave, an open box has boundary edges") {
  auto m = cue_model();
  Session s(*m);
  {
    Box b = make_box(true, false);
    s.encode(b.input(m->config().n_points));
    s.mask_push(V + 0);
    check_row(features_of(s, V + 1), row({{1, 1}, {4, 0.5f}, {5, -0.5f}, {9, 1}, {10, 0.5f}, {11, 0.75f},
                                          {14, 0.75f}, {15, 1}}));
  }
  {
    // without the z = +1 square: its 4 edges are boundary edges (theta 0), S_total = 8;
    // vertex 4 = (-1, -1, +1) has ring {0, 5, 6}: one vertical box edge
    Box b = make_box(false, true);
    s.encode(b.input(m->config().n_points));
    check_row(features_of(s, V + 4), row({{0, 1}, {10, 0.5f}, {11, 0.25f}, {12, 1}, {14, 0.25f}, {15, 1}}));
    check_row(features_of(s, V + 0), row({{0, 1}, {10, 0.5f}, {11, 0.75f}, {14, 0.75f}, {15, 1}}));
    s.mask_push(V + 4);
    check_row(features_of(s, V + 5), row({{1, 1}, {6, 1}, {10, 0.5f}, {11, 0.25f}, {12, 1}, {14, 0.25f},
                                          {15, 1}}));
    s.mask_push(V + 0);  // the vertical edge: 1 of 8
    check_row(features_of(s, seamgen::kEOC), row({{2, 1}, {10, 0.5f}, {11, 0.75f}, {13, 1}, {14, 0.5f},
                                                 {15, 7.0f / 8}}));
  }
}

TEST_CASE("cue model load errors name the key or tensor") {
  const std::vector<uint8_t> good = read_bytes(kDir + "cues_model.sgw");
  REQUIRE(good.size() > 1000);
  CHECK(load_error(good).empty());
  {
    auto b = good;
    rename_tensor(b, "cue_q.weight", "cue_x.weight");
    CHECK(load_error(b) == "bad.sgw: missing tensor cue_q.weight");
  }
  {
    auto b = good;
    patch_i64(b, "pointer.cue_dim", 5);
    CHECK(load_error(b) == "bad.sgw: tensor cue_mlp2.weight has shape [4,8], expected [5,8]");
  }
  {
    auto b = good;
    patch_i64(b, "pointer.cue_hidden", 9);
    CHECK(load_error(b) == "bad.sgw: tensor cue_mlp1.weight has shape [8,16], expected [9,16]");
  }
  {
    auto b = good;
    patch_i64(b, "pointer.cues", 2);
    CHECK_THAT(load_error(b), Catch::Contains("pointer.cues = 2 is not supported"));
  }
  {
    auto b = good;
    patch_i64(b, "pointer.cue_features", 15);
    CHECK_THAT(load_error(b), Catch::Contains("pointer.cue_features = 15") && Catch::Contains("16"));
  }
  {
    auto b = good;
    patch_i64(b, "pointer.cues", 0);
    CHECK_THAT(load_error(b), Catch::Contains("cue_mlp1.weight") &&
                                  Catch::Contains("is not part of the model the metadata describes"));
  }
}

TEST_CASE("cue model: encode needs the faces, a v1 model has no cue features") {
  auto m = cue_model();
  Session s(*m);
  GoldenPart g = golden_part(0);
  seamgen::PartInput in = g.input();
  in.faces = nullptr;
  in.n_faces = 0;
  CHECK_THROWS_WITH(s.encode(in), Catch::Contains("PartInput::faces"));
  in = g.input();
  g.faces[4] = 1000;
  CHECK_THROWS_WITH(s.encode(in), Catch::Contains("face vertex index out of range"));
  auto v1 = Model::load(kDir + "model.sgw");
  Session s1(*v1);
  in.faces = nullptr;
  in.n_faces = 0;
  in.points = nullptr;
  std::vector<float> pts(6 * v1->config().n_points, 0.1f);
  in.points = pts.data();
  in.n_points = v1->config().n_points;
  s1.encode(in);  // faces are optional without cues
  std::vector<float> f(kCueFeatures * (s1.n_vertices() + 2));
  CHECK_THROWS_AS(s1.cue_features(s1.mask_allowed(), f.data()), seamgen::Error);
}

TEST_CASE("a cue decode step allocates nothing") {
  auto m = cue_model();
  Session s(*m);
  s.encode(golden_part(0).input());
  s.encode(golden_part(2).input());  // a smaller part after a larger one: buffers reused
  s.mask_reset();
  std::vector<float> lg(s.n_vertices() + 2);
  seamgen::Pcg32 rng(3, 0xDEC0DE);
  const long before = g_allocations.load();
  int in_tok = -1, in_pos = -1, steps = 0, starts = 0;
  for (int t = 0; t < 400; ++t, ++steps) {
    const float* q = s.forward(in_tok, in_pos, t);
    auto ids = s.mask_allowed();
    starts += in_tok < seamgen::kVertexToken;
    s.step_logits(q, ids, lg.data());
    const int tok = static_cast<int>(ids[seamgen::draw_categorical(lg.data(), ids.size(), 50.0, rng.next_double())]);
    s.mask_push(tok);
    if (tok == seamgen::kEOS) break;
    in_tok = tok;
    in_pos = tok >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
  }
  CHECK(steps > 3);
  CHECK(starts > 1);
  CHECK(g_allocations.load() == before);
}

TEST_CASE("cue model: generate_seams on a whole mesh reproduces the reference's greedy chains") {
  // part_features passes the part's triangles (PartFeatures::faces), so the
  // whole-mesh pipeline decodes with the bonus too.
  auto m = cue_model();
  for (int i = 0; i < n_meshes(); ++i) {
    INFO("mesh " << i);
    const GoldenPart g = golden_part(i);
    seamgen::InputMesh in;
    for (size_t v = 0; v < g.positions.size() / 3; ++v)
      in.positions.push_back({g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]});
    for (size_t f = 0; f < g.faces.size() / 3; ++f) in.add_face({g.faces[3 * f], g.faces[3 * f + 1], g.faces[3 * f + 2]});
    const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, nullptr);
    const auto feats = seamgen::part_features(mesh, m->config().n_points, 7);
    CHECK(feats.faces.size() == 3 * mesh.num_tris());
    seamgen::GenerateOptions o;
    o.greedy = true;
    const auto r = seamgen::generate_seams(*m, mesh, o);
    REQUIRE(r.parts.size() == 1);
    auto expect = seamgen::chains_from_tokens(gi(prefix(i) + "greedy.tokens"));
    for (auto& c : expect)
      for (int& v : c.verts) v = mesh.input_to_vertex[v];
    std::vector<std::vector<int>> got, want;
    for (const auto& c : r.chains()) got.push_back(c.verts);
    for (const auto& c : expect) want.push_back(c.verts);
    CHECK(got == want);
  }
}
