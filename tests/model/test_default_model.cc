// The shipped default model (models/default.sgw, embedded at build time)
// against the reference sampler: greedy and sampled sequences on real
// validation parts, tests/data/golden/default_golden.sgw (written by
// trainer/golden_default.py from the exported weights file itself, so both
// sides run the same bf16-rounded numbers). Skipped (ctest SKIP_RETURN_CODE 4)
// while the build embeds the tiny parity model.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "model/folded_weights.h"
#include "model/generate.h"
#include "seamgen/kernels/kernels.h"
#include "mesh/mesh.h"
#include "model/model.h"
#include "seamgen/weights.h"

#include "golden_tensors.h"
#include "lanes_check.h"

namespace {

namespace wf = seamgen::weights;
using seamgen::Model;
using seamgen::Session;

const std::string kSource = std::string(SEAMGEN_SOURCE_DIR) + "/";
// $SEAMGEN_TEST_DEFAULT_MODEL / $SEAMGEN_TEST_DEFAULT_GOLDEN point the parity
// checks at a newly exported model and its goldens before they replace
// models/default.sgw (the "embeds" case then reports the mismatch).
std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}
const std::string kModelPath = env_or("SEAMGEN_TEST_DEFAULT_MODEL", kSource + "models/default.sgw");
const std::string kGoldenPath =
    env_or("SEAMGEN_TEST_DEFAULT_GOLDEN", kSource + "tests/data/golden/default_golden.sgw");

// Ends the test as skipped (ctest SKIP_RETURN_CODE 4) unless the build embeds
// models/default.sgw and the goldens exist.
void skip_unless_default_model() {
  const std::string src = seamgen::default_model_source();
  const char* why = nullptr;
  if (src == "tests/data/golden/model.sgw")
    why = "the embedded default model is still the tiny parity model tests/data/golden/model.sgw";
  else if (!std::ifstream(kModelPath))
    why = "models/default.sgw does not exist";
  else if (!std::ifstream(kGoldenPath))
    why = "tests/data/golden/default_golden.sgw does not exist (trainer/golden_default.py writes it)";
  if (why) {
    std::printf("SKIPPED: %s (embedded: %s); nothing to check against default_golden.sgw\n", why, src.c_str());
    std::fflush(stdout);
    std::_Exit(4);
  }
}

const wf::WeightsFile& golden() {
  static wf::WeightsFile f = [] {
    auto r = wf::WeightsFile::open(kGoldenPath);
    if (!r.ok()) FAIL(r.status().message());
    return std::move(*r);
  }();
  return f;
}

std::vector<float> gf(const std::string& name) { return golden_tensors::f32(golden(), name); }

std::vector<int> gi(const std::string& name) { return golden_tensors::i32(golden(), name); }

// "m{i}." (built by appending: GCC 12 warns -Wrestrict on "m" + std::to_string(i)).
std::string prefix(int i, const char* end = ".") {
  std::string s = "m";
  s += std::to_string(i);
  s += end;
  return s;
}

int64_t meta_i64(const std::string& key) {
  auto v = golden().metadata().get_i64(key);
  INFO(key);
  REQUIRE(v.ok());
  return *v;
}

std::string part_name(int i) {
  const auto& md = golden().metadata();
  std::string k = "golden.part.";
  k += prefix(i).substr(1);
  auto src = md.get_string(k + "source");
  auto id = md.get_string(k + "id");
  auto nt = md.get_i64(k + "n_triangles");
  std::string name = prefix(i, " ");
  name += src.ok() ? *src : std::string("?");
  name += " (";
  name += nt.ok() ? std::to_string(*nt) : std::string("?");
  name += " tris) ";
  name += id.ok() ? *id : std::string();
  return name;
}

// As tests/model/test_engine.cc builds the engine's input from the stored arrays.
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

GoldenPart golden_part(int i) {
  const std::string p = prefix(i);
  return {gf(p + "positions"), gf(p + "normals"), gf(p + "points"),
          gi(p + "ring_offsets"), gi(p + "ring"), gi(p + "faces")};
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

uint32_t header_checksum(const std::vector<uint8_t>& bytes) {
  REQUIRE(bytes.size() >= 28);
  uint32_t c;
  std::memcpy(&c, bytes.data() + 24, 4);
  return c;
}

std::shared_ptr<const Model> default_file_model() {
  static auto m = Model::load(kModelPath);
  return m;
}

}  // namespace

TEST_CASE("default model: the goldens were made from models/default.sgw, which the build embeds") {
  skip_unless_default_model();
  const std::vector<uint8_t> file = read_bytes(kModelPath);
  INFO("regenerate with: python3 -m trainer.golden_default --ckpt <checkpoint> --weights models/default.sgw");
  CHECK(static_cast<int64_t>(file.size()) == meta_i64("golden.model_size"));
  CHECK(static_cast<int64_t>(header_checksum(file)) == meta_i64("golden.model_checksum"));
  const auto embedded = seamgen::default_model_bytes();
  CHECK(std::string(seamgen::default_model_source()) == "models/default.sgw");
  CHECK(embedded.size() == file.size());
  CHECK(std::equal(embedded.begin(), embedded.end(), file.begin(), file.end()));
  auto m = default_file_model();
  std::printf("[default model] %s, %zu bytes\n", m->summary().c_str(), file.size());
  CHECK(m->config().n_points == meta_i64("golden.n_points"));
  CHECK(m->config().t_max == meta_i64("golden.t_max"));
  if (golden().metadata().find("golden.cues") != nullptr)  // goldens written since the cue bonus
    CHECK(m->config().cues == meta_i64("golden.cues"));
}

TEST_CASE("default model: greedy and sampled sequences are identical to the reference on every golden part") {
  skip_unless_default_model();
  auto m = default_file_model();
  Session s(*m);
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  REQUIRE(n > 0);
  const auto seed = static_cast<uint64_t>(meta_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  std::vector<std::string> differ;
  int tokens = 0;
  for (int i = 0; i < n; ++i) {
    const std::string p = prefix(i);
    const GoldenPart g = golden_part(i);
    s.encode(g.input());
    seamgen::DecodeOptions o;
    o.greedy = true;
    const auto rg = s.decode(o);
    const auto eg = gi(p + "greedy.tokens");
    o.greedy = false;
    o.seed = seed;
    o.temperature = temp;
    const auto rs = s.decode(o);
    const auto es = gi(p + "sampled.tokens");
    tokens += static_cast<int>(eg.size() + es.size());
    auto first_diff = [](const std::vector<int>& a, const std::vector<int>& b) {
      size_t k = 0;
      while (k < a.size() && k < b.size() && a[k] == b[k]) ++k;
      return k;
    };
    const bool gs = rg.tokens == eg, ss = rs.tokens == es;
    std::printf("[default parity] %-3s greedy %3zu tokens %-7s sampled %3zu tokens %-7s %s\n",
                prefix(i, "").c_str(), eg.size(), gs ? "same" : "DIFFERS", es.size(),
                ss ? "same" : "DIFFERS", part_name(i).c_str());
    if (!gs)
      differ.push_back(part_name(i) + ": greedy from step " + std::to_string(first_diff(rg.tokens, eg)) +
                       " (engine " + std::to_string(rg.tokens.size()) + " tokens, reference " +
                       std::to_string(eg.size()) + ")");
    if (!ss)
      differ.push_back(part_name(i) + ": sampled from step " + std::to_string(first_diff(rs.tokens, es)) +
                       " (engine " + std::to_string(rs.tokens.size()) + " tokens, reference " +
                       std::to_string(es.size()) + ")");
  }
  std::string report;
  for (const auto& d : differ) report += "\n  " + d;
  std::printf("[default parity] %zu of %d sequences differ (%d reference tokens)%s\n", differ.size(), 2 * n,
              tokens, report.c_str());
  INFO(differ.size() << " of " << 2 * n << " sequences differ:" << report);
  CHECK(differ.empty());
}

TEST_CASE("default model: sequences decoded side by side equal each decoded alone, on every SIMD target") {
  skip_unless_default_model();
  auto m = Model::default_model();
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  int unique = 0;
  for (int64_t target : seamgen::kernels::testing::supported_targets()) {
    seamgen::kernels::testing::force_target(target);
    INFO("SIMD target " << seamgen::kernels::testing::target_name(target));
    Session alone(*m), lanes(*m, 0, 8);
    for (int i = 0; i < n; i += 4) {  // a quarter of the golden parts per target
      INFO("part " << part_name(i));
      const GoldenPart g = golden_part(i);
      alone.encode(g.input());
      lanes.encode(g.input());
      unique += seamgen_test::check_lanes_equal_alone(alone, lanes);
    }
  }
  seamgen::kernels::testing::force_target(0);
  CHECK(unique > 0);  // the lanes really left the batch at different steps
}

TEST_CASE("default model: samples decoded side by side share rows while they agree, split when not") {
  auto m = Model::default_model();
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  Session alone(*m), lanes(*m, 0, 8);
  seamgen_test::SharedLanes low, high;
  for (int i = 0; i < n; ++i) {
    INFO("part " << part_name(i));
    const GoldenPart g = golden_part(i);
    alone.encode(g.input());
    lanes.encode(g.input());
    seamgen_test::check_shared_samples(alone, lanes, 0.1, low);
    seamgen_test::check_shared_samples(alone, lanes, 1.0, high);
  }
  INFO("T 0.1: " << low.rows << " rows for " << low.lane_steps << " lane steps; T 1: " << high.rows << " for "
                 << high.lane_steps);
  // Agreeing samples cost one row: at T = 0.1 a third fewer rows than steps
  // on these golden parts (5,209 for 7,820).
  CHECK(low.shared > 0);
  CHECK(low.rows * 4 < low.lane_steps * 3);
  // Both paths ran: some batches split (and still equal each alone).
  CHECK(low.split + high.split > 0);
}

TEST_CASE("default model: bf16 encoder products (EncoderMath::kBF16): deviation and sequences") {
  // The same file loaded with bf16 encoder GEMMs next to the f32 one: the
  // encoder's outputs (shape tokens, candidates, pointer keys) against f32,
  // then how many golden greedy and sampled sequences stay identical.
  skip_unless_default_model();
  seamgen::ModelOptions mo;
  mo.encoder_math = seamgen::EncoderMath::kBF16;
  auto mb = Model::load(kModelPath, mo);
  auto mf = default_file_model();
  Session sb(*mb), sf(*mf);
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  const auto seed = static_cast<uint64_t>(meta_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  // max |b - f| / max |f| and RMS(b - f) / RMS(f) over all parts
  auto dev = [](std::span<const float> b, std::span<const float> f, double* max_rel, double* num, double* den) {
    double mf = 0.0, md = 0.0;
    for (size_t i = 0; i < f.size(); ++i) {
      mf = std::max(mf, std::fabs(double{f[i]}));
      md = std::max(md, std::fabs(double{b[i]} - f[i]));
      *num += (double{b[i]} - f[i]) * (double{b[i]} - f[i]);
      *den += double{f[i]} * f[i];
    }
    *max_rel = std::max(*max_rel, md / std::max(mf, 1e-30));
  };
  double z_max = 0, z_num = 0, z_den = 0, c_max = 0, c_num = 0, c_den = 0, k_max = 0, k_num = 0, k_den = 0;
  int same = 0, tokens = 0;
  std::string differ;
  for (int i = 0; i < n; ++i) {
    const std::string p = prefix(i);
    const GoldenPart g = golden_part(i);
    sb.encode(g.input());
    sf.encode(g.input());
    dev(sb.shape_tokens(), sf.shape_tokens(), &z_max, &z_num, &z_den);
    dev(sb.candidates(), sf.candidates(), &c_max, &c_num, &c_den);
    dev(sb.keys(), sf.keys(), &k_max, &k_num, &k_den);
    seamgen::DecodeOptions o;
    o.greedy = true;
    const auto eg = gi(p + "greedy.tokens");
    const bool gs = sb.decode(o).tokens == eg;
    o.greedy = false;
    o.seed = seed;
    o.temperature = temp;
    const auto es = gi(p + "sampled.tokens");
    const bool ss = sb.decode(o).tokens == es;
    same += gs + ss;
    tokens += static_cast<int>(eg.size() + es.size());
    for (const char* kind : {gs ? "" : "greedy", ss ? "" : "sampled"}) {
      if (*kind == 0) continue;
      differ += "\n  ";
      differ += part_name(i);
      differ += ' ';
      differ += kind;
    }
  }
  std::printf("[default bf16 encoder] vs f32: shape tokens max %.2e rms %.2e, candidates max %.2e rms %.2e, "
              "keys max %.2e rms %.2e (relative)\n",
              z_max, std::sqrt(z_num / z_den), c_max, std::sqrt(c_num / c_den), k_max, std::sqrt(k_num / k_den));
  std::printf("[default bf16 encoder] %d of %d sequences identical to the reference (%d tokens)%s\n", same, 2 * n,
              tokens, differ.c_str());
  // bf16 rounding of activations, ~2^-9 per product. The sequences are
  // reported, not required: some differ (2026-12-15: 39 of 42 identical).
  // kBF16 is the CLI's default; bench/encoder_math_quality.py shows the same
  // seam quality against the artists' seams on 300 evaluation parts.
  CHECK(std::sqrt(k_num / k_den) < 1e-2);
  CHECK(std::sqrt(c_num / c_den) < 1e-2);
  CHECK(std::sqrt(z_num / z_den) < 1e-2);
}

TEST_CASE("default model: bf16 encoder products give the same sequences on every SIMD target, with or "
          "without vdpbf16ps") {
  // The CLI's default arithmetic: every product of two bf16 values is exact
  // in f32, so the encoder GEMMs give the same bits with or without
  // vdpbf16ps and with or without FMA. The greedy and sampled sequences of
  // every golden part, made on each SIMD target this CPU supports (and with
  // vdpbf16ps off), are compared with the ones of the normal dispatch.
  skip_unless_default_model();
  namespace kt = seamgen::kernels::testing;
  seamgen::ModelOptions mo;
  mo.encoder_math = seamgen::EncoderMath::kBF16;
  auto mb = Model::load(kModelPath, mo);
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  const auto seed = static_cast<uint64_t>(meta_i64("golden.decode_seed"));
  const double temp = *golden().metadata().get_f64("golden.temperature");
  auto sequences = [&] {
    Session s(*mb);
    std::vector<std::vector<int>> out;
    for (int i = 0; i < n; ++i) {
      s.encode(golden_part(i).input());
      seamgen::DecodeOptions o;
      o.greedy = true;
      out.push_back(s.decode(o).tokens);
      o.greedy = false;
      o.seed = seed;
      o.temperature = temp;
      out.push_back(s.decode(o).tokens);
    }
    return out;
  };
  const auto ref = sequences();
  struct Run {
    int64_t target;
    bool dot;
  };
  std::vector<Run> runs;
  for (int64_t t : kt::supported_targets()) runs.push_back({t, true});
  if (kt::bf16_dot_active()) runs.push_back({0, false});
  for (const Run& r : runs) {
    kt::force_target(r.target);
    kt::use_bf16_dot(r.dot);
    const auto got = sequences();
    kt::use_bf16_dot(true);
    kt::force_target(0);
    int same = 0;
    for (size_t i = 0; i < ref.size(); ++i) same += got[i] == ref[i];
    std::printf("[default bf16 targets] %s%s: %d of %zu sequences as the normal dispatch\n",
                r.target ? kt::target_name(r.target) : "dispatch", r.dot ? "" : ", vdpbf16ps off", same, ref.size());
    // Required where the target has FMA (x86: AVX2 and up): the element-wise
    // kernels (exp, GELU, LayerNorm) then round alike. SSE4, SSSE3 and the
    // scalar target add without fusing; there one of the 42 differed
    // (2026-12-15), so they are reported only.
    const bool fma = r.target == 0 || std::strncmp(kt::target_name(r.target), "AVX", 3) == 0;
    INFO((r.target ? kt::target_name(r.target) : "dispatch") << (r.dot ? "" : ", vdpbf16ps off"));
    if (fma) CHECK(same == static_cast<int>(ref.size()));
  }
}

TEST_CASE("default model: the golden points are the engine's own for a one-part mesh") {
  // golden_default.py samples the stored (unit-box) positions with the seed a
  // one-part mesh uses (component 0: the seed itself); part_features on a
  // mesh of those positions re-normalises and samples in float64 again, so
  // only the float32 rounding of the stored positions separates the two.
  skip_unless_default_model();
  const int n = static_cast<int>(meta_i64("golden.meshes"));
  const auto seed = static_cast<uint64_t>(meta_i64("golden.point_seed"));
  CHECK(seamgen::component_seed(seed, 0) == seed);
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    INFO(part_name(i));
    const GoldenPart g = golden_part(i);
    seamgen::InputMesh in;
    for (size_t v = 0; v < g.positions.size() / 3; ++v)
      in.positions.push_back({g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]});
    for (size_t f = 0; f < g.faces.size() / 3; ++f) in.add_face({g.faces[3 * f], g.faces[3 * f + 1], g.faces[3 * f + 2]});
    const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, nullptr);
    REQUIRE(mesh.num_vertices() == g.positions.size() / 3);
    REQUIRE(mesh.num_tris() == g.faces.size() / 3);
    const auto f = seamgen::part_features(mesh, static_cast<int>(meta_i64("golden.n_points")), seed);
    REQUIRE(f.points.size() == g.points.size());
    double ep = 0;
    for (size_t k = 0; k < f.points.size(); k += 6)
      for (int c = 0; c < 3; ++c) ep = std::max(ep, std::fabs(double(f.points[k + c]) - g.points[k + c]));
    worst = std::max(worst, ep);
    CHECK(ep < 1e-5);
  }
  std::printf("[default points] %d parts, max |point - golden| %.1e\n", n, worst);
}

TEST_CASE("default model: the attention folds made at build time equal those made at run time", "[fold]") {
  namespace k = seamgen::kernels;
  REQUIRE_FALSE(seamgen::default_model_folded_bytes().empty());  // seamgen_default_folds is linked
  for (const seamgen::EncoderMath math : {seamgen::EncoderMath::kF32, seamgen::EncoderMath::kBF16}) {
    const auto model = seamgen::Model::default_model(math);
    const seamgen::FoldedWeights& built = model->folded();
    const auto run = seamgen::fold_weights(*model);
    // Taken in place: no source matrices were folded for `built`.
    CHECK(built.vx_wqt.empty());
    CHECK(built.pt_a.empty());
    CHECK((!run->vx_wqt.empty() || !run->pt_a.empty()));
    auto same = [](const k::PackedMatrix& a, const k::PackedMatrix& b) {
      REQUIRE(a.rows() == b.rows());
      REQUIRE(a.cols() == b.cols());
      const size_t n = a.rows(), kk = a.cols();
      const size_t f32 = (n + k::kPackedPanel - 1) / k::kPackedPanel * kk * k::kPackedPanel * sizeof(float);
      CHECK(std::memcmp(a.f32(), b.f32(), f32) == 0);
      CHECK(std::memcmp(a.pairs(), b.pairs(), k::pairs_elems(n, kk) * sizeof(k::bf16)) == 0);
    };
    REQUIRE(built.vx_wqt_p.size() == run->vx_wqt_p.size());
    REQUIRE(built.vx_wo_p.size() == run->vx_wo_p.size());
    for (size_t i = 0; i < run->vx_wqt_p.size(); ++i) {
      same(built.vx_wqt_p[i], run->vx_wqt_p[i]);
      same(built.vx_wo_p[i], run->vx_wo_p[i]);
    }
    REQUIRE(built.pt_a_p.empty() == run->pt_a_p.empty());
    if (!run->pt_a_p.empty()) same(built.pt_a_p, run->pt_a_p);
    CHECK(built.pt_ab == run->pt_ab);
    REQUIRE(built.pt_wv_p.size() == run->pt_wv_p.size());
    for (size_t h = 0; h < run->pt_wv_p.size(); ++h) same(built.pt_wv_p[h], run->pt_wv_p[h]);
    CHECK(built.vert_bt == run->vert_bt);
    CHECK(built.point_bt == run->point_bt);
  }
}
