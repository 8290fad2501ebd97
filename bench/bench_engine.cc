// Engine benchmarks (llama-bench style): one decoder step at positions 0, 200
// and 400, the per-part encoder by vertex count, and a whole part (features +
// encode + greedy decode to [EOS] or T_max), on one thread.
//
//   bench_engine [--model=PATH] [--cue-model=PATH] [--matrices=bf16|f32] [--target=NAME]
//                [google-benchmark flags]
//
// --target forces the kernels' dispatch to one SIMD target this CPU runs
// (AVX2, AVX3, ...: Highway's names), so both can be timed on one machine.
// --matrices converts the weight matrices at load (ModelOptions::matrices);
// default: as stored in the file.
// PATH defaults to $SEAMGEN_BENCH_MODEL, else the embedded default model
// (the tiny parity model unless models/default.sgw was present at build
// time). bench/vs_pytorch.py writes a d128 model to benchmark with. Every row
// carries the model, the SIMD target and the thread count in the context
// block; use --benchmark_repetitions=5 for mean / median / stddev.
//
// The *Cues benchmarks time a model with the pointer cue bonus (pointer.cues
// = 1), --cue-model=PATH or $SEAMGEN_BENCH_CUE_MODEL (skipped without one),
// with the bonus off (cues:0, the plain pointer logits of the same model)
// and on (cues:1): a decoder step inside a chain (the 1-ring allowed), a step
// at a chain start (every vertex allowed), and a whole part. A d128c-shaped
// model with random weights (one command line, joined):
//   /usr/bin/python3 -c "import torch; from trainer.config import model_config;
//     from trainer.model import SeamModel; from trainer.export import export;
//     torch.manual_seed(0); m = SeamModel(model_config('d128c'));
//     torch.nn.init.normal_(m.cue_q.weight, std=0.3); export(m, 'out/d128c.sgw', bf16='matrices')"
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "model/generate.h"
#include "seamgen/kernels/kernels.h"
#include "mesh/mesh.h"
#include "model/model.h"

namespace {

std::shared_ptr<const seamgen::Model> g_model;
std::shared_ptr<const seamgen::Model> g_model_bf16;  // g_model with EncoderMath::kBF16
std::shared_ptr<const seamgen::Model> g_cue_model;  // --cue-model (pointer.cues = 1)

// A closed, capped and slightly twisted cylinder: `around` x `rings` grid
// plus two cap centres; 2 * around * rings triangles.
seamgen::Mesh cylinder(int around, int rings) {
  seamgen::InputMesh in;
  for (int r = 0; r < rings; ++r) {
    const double y = 2.0 * r / (rings - 1) - 1.0;
    const double rad = 0.6 + 0.2 * std::sin(1.3 * r);
    for (int a = 0; a < around; ++a) {
      const double th = 2 * M_PI * a / around + 0.1 * r;
      in.positions.push_back({rad * std::cos(th), y, rad * std::sin(th)});
    }
  }
  const int bot = rings * around, top = bot + 1;
  in.positions.push_back({0, -1.2, 0});
  in.positions.push_back({0, 1.2, 0});
  auto vid = [&](int r, int a) { return static_cast<int64_t>(r * around + (a % around)); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int a = 0; a < around; ++a) {
      in.add_face({vid(r, a), vid(r + 1, a), vid(r, a + 1)});
      in.add_face({vid(r, a + 1), vid(r + 1, a), vid(r + 1, a + 1)});
    }
  for (int a = 0; a < around; ++a) {
    in.add_face({bot, vid(0, a), vid(0, a + 1)});
    in.add_face({top, vid(rings - 1, a + 1), vid(rings - 1, a)});
  }
  return seamgen::build_mesh(in, {}, nullptr);
}

// Vertex counts ~ around * rings.
seamgen::Mesh mesh_with_vertices(int n) {
  const int around = std::max(4, static_cast<int>(std::sqrt(n * 1.5)));
  const int rings = std::max(2, n / around);
  return cylinder(around, rings);
}

// One decoder step at global position `pos` (KV cache filled up to pos).
void BM_DecodeStep(benchmark::State& state) {
  const int pos = static_cast<int>(state.range(0));
  const seamgen::Mesh mesh = mesh_with_vertices(200);
  const auto f = seamgen::part_features(mesh, g_model->config().n_points, 0);
  seamgen::Session s(*g_model, 401);
  s.encode(f.input());
  for (int t = 0; t < pos; ++t) s.forward(t == 0 ? -1 : 2 + t % 50, t == 0 ? -1 : t % 7, t);
  std::vector<uint32_t> ids = {0, 1, 5, 6, 7, 8, 9, 10};
  std::vector<float> lg(ids.size());
  for (auto _ : state) {
    const float* q = s.forward(2 + pos % 50, 3, pos);
    s.logits(q, ids.data(), lg.data(), ids.size());
    benchmark::DoNotOptimize(lg.data());
  }
}
BENCHMARK(BM_DecodeStep)->ArgName("pos")->Arg(0)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);

// One decoder step of `lanes` sequences side by side (Session::forward_rows)
// at global position `pos`, each lane's KV cache filled up to pos: lanes:1 is
// BM_DecodeStep's work, lanes:8 what --candidates 8 costs per step.
void BM_DecodeStepLanes(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  const int pos = static_cast<int>(state.range(1));
  const seamgen::Mesh mesh = mesh_with_vertices(200);
  const auto f = seamgen::part_features(mesh, g_model->config().n_points, 0);
  seamgen::Session s(*g_model, 401, lanes);
  s.encode(f.input());
  std::vector<int> tok(lanes), cpos(lanes), lane(lanes);
  for (int j = 0; j < lanes; ++j) lane[j] = j;
  for (int t = 0; t < pos; ++t) {
    for (int j = 0; j < lanes; ++j) {
      tok[j] = t == 0 ? -1 : 2 + (t + 7 * j) % 50;
      cpos[j] = t == 0 ? -1 : t % 7;
    }
    s.forward_rows(tok.data(), cpos.data(), lane.data(), lanes, t);
  }
  for (int j = 0; j < lanes; ++j) {
    tok[j] = 2 + (pos + 7 * j) % 50;
    cpos[j] = 3;
  }
  for (auto _ : state) {
    const float* q = s.forward_rows(tok.data(), cpos.data(), lane.data(), lanes, pos);
    benchmark::DoNotOptimize(q);
  }
  state.counters["lane_steps/s"] = benchmark::Counter(lanes, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DecodeStepLanes)->ArgNames({"lanes", "pos"})->ArgsProduct({{1, 2, 4, 8}, {0, 200}})
    ->Unit(benchmark::kMicrosecond);

// The cue model encoded on a ~200-vertex part, its decoder filled to `pos`
// along a chain that starts at vertex 0 and follows the 1-ring (the last
// allowed vertex at each step), so the mask and the cue state are those of a
// real chain. Returns the input token and chain position of step `pos`.
struct ChainState {
  int token = -1, chain_pos = -1;
};
ChainState walk_chain(seamgen::Session& s, const seamgen::PartFeatures& f, int pos) {
  s.encode(f.input());
  s.mask_reset();
  ChainState st;
  std::vector<float> lg(s.n_vertices() + 2);
  for (int t = 0; t < pos; ++t) {
    const float* q = s.forward(st.token, st.chain_pos, t);
    auto ids = s.mask_allowed();
    s.step_logits(q, ids, lg.data());
    int tok = t == 0 ? seamgen::kVertexToken : static_cast<int>(ids[ids.size() - 1]);
    if (tok < seamgen::kVertexToken) tok = seamgen::kEOC;  // no vertex left: a new chain
    if (tok == seamgen::kEOC && s.mask_chain_pos() < 0) tok = static_cast<int>(ids[ids.size() - 1]);
    s.mask_push(tok);
    st.token = tok;
    st.chain_pos = tok >= seamgen::kVertexToken ? s.mask_chain_pos() : -1;
  }
  return st;
}

// One decoder step inside a chain at position `pos` with the cue model:
// forward + the allowed list (the 1-ring) + its logits, with the bonus off
// (cues:0) or on (cues:1).
void BM_DecodeStepCues(benchmark::State& state) {
  if (!g_cue_model) return state.SkipWithError("no cue model (--cue-model=PATH)");
  const int pos = static_cast<int>(state.range(0));
  const bool cues = state.range(1) != 0;
  const seamgen::Mesh mesh = mesh_with_vertices(200);
  const auto f = seamgen::part_features(mesh, g_cue_model->config().n_points, 0);
  seamgen::Session s(*g_cue_model, 401);
  const ChainState st = walk_chain(s, f, pos);
  std::vector<float> lg(s.n_vertices() + 2);
  size_t n = 0;
  for (auto _ : state) {
    const float* q = s.forward(st.token, st.chain_pos, pos);
    const auto ids = s.mask_allowed();
    if (cues) s.step_logits(q, ids, lg.data());
    else s.logits(q, ids.data(), lg.data(), ids.size());
    n = ids.size();
    benchmark::DoNotOptimize(lg.data());
  }
  state.counters["allowed"] = static_cast<double>(n);
}
BENCHMARK(BM_DecodeStepCues)->ArgNames({"pos", "cues"})->ArgsProduct({{1, 200, 399}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// A step at a chain start (every vertex with a free edge allowed) at
// position 200 of a part with `verts` vertices, bonus off / on.
void BM_ChainStartCues(benchmark::State& state) {
  if (!g_cue_model) return state.SkipWithError("no cue model (--cue-model=PATH)");
  const bool cues = state.range(1) != 0;
  const seamgen::Mesh mesh = mesh_with_vertices(static_cast<int>(state.range(0)));
  const auto f = seamgen::part_features(mesh, g_cue_model->config().n_points, 0);
  seamgen::Session s(*g_cue_model, 401);
  s.encode(f.input());
  const int pos = 200;
  for (int t = 0; t < pos; ++t) s.forward(t == 0 ? -1 : 2 + t % 50, t == 0 ? -1 : t % 7, t);
  s.mask_reset();
  std::vector<float> lg(s.n_vertices() + 2);
  size_t n = 0;
  for (auto _ : state) {
    const float* q = s.forward(seamgen::kEOC, -1, pos);
    const auto ids = s.mask_allowed();
    if (cues) s.step_logits(q, ids, lg.data());
    else s.logits(q, ids.data(), lg.data(), ids.size());
    n = ids.size();
    benchmark::DoNotOptimize(lg.data());
  }
  state.counters["allowed"] = static_cast<double>(n);
}
BENCHMARK(BM_ChainStartCues)->ArgNames({"verts", "cues"})->ArgsProduct({{200, 1000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// A whole part through generate_seams with the cue model (greedy, one
// thread): ms per decoder step with the bonus.
void BM_WholePartCues(benchmark::State& state) {
  if (!g_cue_model) return state.SkipWithError("no cue model (--cue-model=PATH)");
  const seamgen::Mesh mesh = mesh_with_vertices(static_cast<int>(state.range(0)));
  seamgen::GenerateOptions o;
  o.greedy = true;
  o.threads = 1;
  double steps = 0, dec = 0;
  for (auto _ : state) {
    const auto r = seamgen::generate_seams(*g_cue_model, mesh, o);
    steps = r.stats.steps;
    dec += r.stats.decode_ms;
  }
  state.counters["verts"] = static_cast<double>(mesh.num_vertices());
  state.counters["steps"] = steps;
  state.counters["decode_ms"] = dec / state.iterations();
  state.counters["ms_per_step"] = steps > 0 ? dec / state.iterations() / steps : 0;
}
BENCHMARK(BM_WholePartCues)->ArgName("verts")->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

// Per-part encoder (features excluded) by vertex count, with f32 GEMMs
// (bf16:0, the model as loaded) and with bf16 products (bf16:1, the same
// file loaded with ModelOptions::encoder_math = kBF16).
void BM_Encode(benchmark::State& state) {
  const seamgen::Mesh mesh = mesh_with_vertices(static_cast<int>(state.range(0)));
  const seamgen::Model& model = state.range(1) ? *g_model_bf16 : *g_model;
  const auto f = seamgen::part_features(mesh, model.config().n_points, 0);
  seamgen::Session s(model);
  for (auto _ : state) s.encode(f.input());
  state.counters["verts"] = static_cast<double>(mesh.num_vertices());
  state.counters["tris"] = static_cast<double>(mesh.num_tris());
}
BENCHMARK(BM_Encode)->ArgNames({"verts", "bf16"})->ArgsProduct({{50, 200, 500, 1000, 2000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// Features (normalise, normals, surface points) by vertex count.
void BM_Features(benchmark::State& state) {
  const seamgen::Mesh mesh = mesh_with_vertices(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(seamgen::part_features(mesh, g_model->config().n_points, 0));
}
BENCHMARK(BM_Features)->ArgName("verts")->Arg(50)->Arg(1000)->Unit(benchmark::kMillisecond);

// A whole part through generate_seams (one thread, greedy).
void BM_WholePart(benchmark::State& state) {
  const seamgen::Mesh mesh = mesh_with_vertices(static_cast<int>(state.range(0)));
  seamgen::GenerateOptions o;
  o.greedy = true;
  o.threads = 1;
  double steps = 0, enc = 0, dec = 0;
  for (auto _ : state) {
    const auto r = seamgen::generate_seams(*g_model, mesh, o);
    steps = r.stats.steps;
    enc += r.stats.encode_ms;
    dec += r.stats.decode_ms;
  }
  state.counters["verts"] = static_cast<double>(mesh.num_vertices());
  state.counters["steps"] = steps;
  state.counters["encode_ms"] = enc / state.iterations();
  state.counters["decode_ms"] = dec / state.iterations();
  state.counters["ms_per_step"] = steps > 0 ? dec / state.iterations() / steps : 0;
}
BENCHMARK(BM_WholePart)->ArgName("verts")->Arg(50)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

// Eight parts of ~50 vertices in one mesh, decoded with 1..n threads
// (components in parallel; the result does not depend on the count).
void BM_EightParts(benchmark::State& state) {
  seamgen::InputMesh in;
  const seamgen::Mesh part = mesh_with_vertices(50);
  for (int c = 0; c < 8; ++c) {
    const int64_t base = static_cast<int64_t>(in.positions.size());
    for (const auto& p : part.positions) in.positions.push_back({p[0] + 3.0 * c, p[1], p[2]});
    for (const auto& t : part.tris) in.add_face({base + t[0], base + t[1], base + t[2]});
  }
  const seamgen::Mesh mesh = seamgen::build_mesh(in, {}, nullptr);
  seamgen::GenerateOptions o;
  o.greedy = true;
  o.threads = static_cast<int>(state.range(0));
  double steps = 0;
  for (auto _ : state) steps = seamgen::generate_seams(*g_model, mesh, o).stats.steps;
  state.counters["steps"] = steps;
}
BENCHMARK(BM_EightParts)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  std::string path, cue_path;
  if (const char* e = std::getenv("SEAMGEN_BENCH_MODEL")) path = e;
  if (const char* e = std::getenv("SEAMGEN_BENCH_CUE_MODEL")) cue_path = e;
  std::vector<char*> rest;
  std::string target;
  seamgen::ModelOptions mo;
  bool convert = false;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--model=", 8) == 0) {
      path = argv[i] + 8;
    } else if (std::strncmp(argv[i], "--cue-model=", 12) == 0) {
      cue_path = argv[i] + 12;
    } else if (std::strncmp(argv[i], "--target=", 9) == 0) {
      target = argv[i] + 9;
    } else if (std::strcmp(argv[i], "--matrices=bf16") == 0) {
      mo.matrices = seamgen::MatrixType::kBF16;
      convert = true;
    } else if (std::strcmp(argv[i], "--matrices=f32") == 0) {
      mo.matrices = seamgen::MatrixType::kF32;
      convert = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (convert && path.empty()) {
    const auto bytes = seamgen::default_model_bytes();
    g_model = seamgen::Model::from_bytes(bytes.data(), bytes.size(), mo,
                                         std::string("embedded:") + seamgen::default_model_source());
  } else {
    g_model = path.empty() ? seamgen::Model::default_model() : seamgen::Model::load(path, mo);
  }
  {
    seamgen::ModelOptions mb = mo;
    mb.encoder_math = seamgen::EncoderMath::kBF16;
    const auto bytes = seamgen::default_model_bytes();
    g_model_bf16 = path.empty() ? seamgen::Model::from_bytes(bytes.data(), bytes.size(), mb,
                                                             std::string("embedded:") + seamgen::default_model_source())
                                : seamgen::Model::load(path, mb);
  }
  benchmark::AddCustomContext("model", path.empty() ? std::string("embedded:") + seamgen::default_model_source() : path);
  benchmark::AddCustomContext("model_config", g_model->summary());
  if (!cue_path.empty()) {
    g_cue_model = seamgen::Model::load(cue_path, mo);
    if (!g_cue_model->config().cues) {
      std::fprintf(stderr, "%s: pointer.cues is 0; --cue-model needs a model with the cue bonus\n", cue_path.c_str());
      return 2;
    }
    benchmark::AddCustomContext("cue_model", cue_path);
    benchmark::AddCustomContext("cue_model_config", g_cue_model->summary());
  }
  if (!target.empty()) {
    bool found = false;
    for (int64_t t : seamgen::kernels::testing::supported_targets())
      if (target == seamgen::kernels::testing::target_name(t)) {
        seamgen::kernels::testing::force_target(t);
        found = true;
      }
    if (!found) {
      std::fprintf(stderr, "--target=%s: not a SIMD target this CPU runs (", target.c_str());
      for (int64_t t : seamgen::kernels::testing::supported_targets())
        std::fprintf(stderr, " %s", seamgen::kernels::testing::target_name(t));
      std::fprintf(stderr, " )\n");
      return 2;
    }
  }
  benchmark::AddCustomContext("simd_target", seamgen::kernels::simd_target());
  benchmark::AddCustomContext("threads", "1 (BM_EightParts: its argument)");
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
