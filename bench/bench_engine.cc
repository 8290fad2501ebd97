// Engine benchmarks (llama-bench style): one decoder step at positions 0, 200
// and 400, the per-part encoder by vertex count, and a whole part (features +
// encode + greedy decode to [EOS] or T_max), on one thread.
//
//   bench_engine [--model=PATH] [--cue-model=PATH] [--matrices=bf16|f32] [--target=NAME]
//                [google-benchmark flags]
//   bench_engine --seamgen_decode_check [--max_bound_ratio=2.5] [--min_rows_peak=0.7] [--max_candidates_ratio=3]
//                [--model=PATH] [--matrices=bf16|f32] [--target=NAME]
//
// --seamgen_decode_check: a short self-timed pass (about 1.5 s; CTest
// decode_speed_check) that prints a table and exits 1 if a limit is broken.
// On the loaded model it times, in interleaved rounds (thread CPU time,
// medians of 21 batches of >= 2 ms, so machine noise hits every piece):
//  - a decoder step (as BM_DecodeStep) at positions 0 and 200 against its
//    bandwidth bound: the bytes it must read (the decoder layers' weight
//    matrices as stored + the KV cache at that position) over the read
//    bandwidth of kernels::dot on a buffer of that size; fails above
//    --max_bound_ratio;
//  - kernels::gemv_rows with 8 rows on bf16 weights of the decoder's shapes
//    against the f32 FMA peak (testing::fma_peak_loop); fails below
//    --min_rows_peak of it. gemv (one row) is printed beside it;
//  - an 8-lane Session::forward_rows step against 8 one-lane steps
//    (printed, no limit);
//  - best of K on a whole part (generate_seams, K = 8 against 1): on a
//    50-vertex cylinder, whose samples mostly agree and are forwarded as one
//    row (fails above --max_candidates_ratio, default 3); on the bundled
//    capsule, whose samples part early (printed, no limit).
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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "model/generate.h"
#include "seamgen/kernels/kernels.h"
#include "self_timing.h"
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
// The inputs of `lanes` sequences side by side (lane j's tokens shifted by
// 7 j), with every lane's KV cache filled to `pos`: tok, cpos and lane are
// then the rows of step `pos` for forward_rows.
struct LaneRows {
  std::vector<int> tok, cpos, lane;
};
LaneRows fill_lanes(seamgen::Session& s, int lanes, int pos) {
  LaneRows r{std::vector<int>(lanes), std::vector<int>(lanes), std::vector<int>(lanes)};
  for (int j = 0; j < lanes; ++j) r.lane[j] = j;
  for (int t = 0; t < pos; ++t) {
    for (int j = 0; j < lanes; ++j) {
      r.tok[j] = t == 0 ? -1 : 2 + (t + 7 * j) % 50;
      r.cpos[j] = t == 0 ? -1 : t % 7;
    }
    s.forward_rows(r.tok.data(), r.cpos.data(), r.lane.data(), lanes, t);
  }
  for (int j = 0; j < lanes; ++j) {
    r.tok[j] = 2 + (pos + 7 * j) % 50;
    r.cpos[j] = 3;
  }
  return r;
}

void BM_DecodeStepLanes(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  const int pos = static_cast<int>(state.range(1));
  const seamgen::Mesh mesh = mesh_with_vertices(200);
  const auto f = seamgen::part_features(mesh, g_model->config().n_points, 0);
  seamgen::Session s(*g_model, 401, lanes);
  s.encode(f.input());
  LaneRows rows = fill_lanes(s, lanes, pos);
  auto &tok = rows.tok, &cpos = rows.cpos, &lane = rows.lane;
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

// Loading the embedded default model as a process does (Model::default_model:
// the file parsed in place, the build's prepacked layouts and folds bound),
// without the once-per-process cache.
void BM_DefaultModelLoad(benchmark::State& state) {
  const auto bytes = seamgen::default_model_bytes();
  seamgen::ModelOptions mo;
  mo.encoder_math = seamgen::EncoderMath::kBF16;
  mo.verify_checksum = false;
  mo.borrow_bytes = true;
  mo.prepacked = seamgen::default_model_packed_bytes();
  mo.prefolded = seamgen::default_model_folded_bytes();
  for (auto _ : state) benchmark::DoNotOptimize(seamgen::Model::from_bytes(bytes.data(), bytes.size(), mo));
}
BENCHMARK(BM_DefaultModelLoad)->Unit(benchmark::kMicrosecond);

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

// Best-of-K options whose score is the seam vertex count (cheap).
seamgen::GenerateOptions candidates_options(int K) {
  seamgen::GenerateOptions o;
  o.threads = 1;
  o.candidates = K;
  o.score = [](const seamgen::Mesh&, const std::vector<seamgen::Chain>& chains) {
    double n = 0;
    for (const auto& c : chains) n += static_cast<double>(c.verts.size());
    return std::vector<double>{n};
  };
  return o;
}

// Best of K on a whole part (generate_seams, one thread, sampled at the
// default temperature): K = 1 against K = 8 decoded side by side, where
// samples that agree are one row (Session::decode_lanes). The candidates are
// scored by their seam vertex count only, so this times the model; the CLI's
// atlas score adds one atlas per distinct candidate.
void time_candidates(benchmark::State& state, const seamgen::Mesh& mesh, int K) {
  const seamgen::GenerateOptions o = candidates_options(K);
  double steps = 0, rows = 0;
  for (auto _ : state) {
    const auto r = seamgen::generate_seams(*g_model, mesh, o);
    steps = r.stats.steps;
    rows = static_cast<double>(r.stats.decode_rows);
  }
  state.counters["steps"] = steps;
  state.counters["decode_rows"] = rows;
}
void BM_Candidates(benchmark::State& state) {
  time_candidates(state, mesh_with_vertices(static_cast<int>(state.range(0))), static_cast<int>(state.range(1)));
}
BENCHMARK(BM_Candidates)->ArgNames({"verts", "K"})->ArgsProduct({{50, 200, 1000}, {1, 8}})
    ->Unit(benchmark::kMillisecond);

// The same on the bundled example asset (apps/examples/capsule.obj), the
// part README's first command cuts.
const seamgen::Mesh& capsule_mesh() {
  static const seamgen::Mesh m =
      seamgen::build_mesh(seamgen::load_mesh(SEAMGEN_SOURCE_DIR "/apps/examples/capsule.obj"), {}, nullptr);
  return m;
}
void BM_CandidatesCapsule(benchmark::State& state) {
  time_candidates(state, capsule_mesh(), static_cast<int>(state.range(0)));
}
BENCHMARK(BM_CandidatesCapsule)->ArgName("K")->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);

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

// ---------------------------------------------------------------------------
// --seamgen_decode_check: the decode step against its bounds, self-timed.

using seamgen_bench::calibrate;
using seamgen_bench::median;
using seamgen_bench::seconds_per_call;

// Bytes of a Linear's weight matrix as stored (what a gemv on it reads).
size_t matrix_bytes(const seamgen::Linear& L) {
  return static_cast<size_t>(L.out) * static_cast<size_t>(L.in) * (L.w16 ? 2 : 4);
}

// One timed piece of the check: `fn` per call, `work` (bytes or
// multiply-adds) per call, its batches' seconds per call.
struct Piece {
  Piece(std::function<void()> f, double w) : fn(std::move(f)), work(w) {}
  std::function<void()> fn;
  double work = 0;
  size_t iters = 0;
  std::vector<double> t;
  double per_call() const { return median(t); }
  double rate() const { return work / per_call(); }
};

int run_decode_check(double max_bound_ratio, double min_rows_peak, double max_candidates_ratio) {
  namespace k = seamgen::kernels;
  const seamgen::Model& model = *g_model;
  const seamgen::ModelConfig& c = model.config();
  const size_t d = c.d, dff = static_cast<size_t>(c.ffn_mult) * d;
  constexpr int kRounds = 21;
  constexpr double kBatchS = 0.002;
  constexpr int kPositions[2] = {0, 200};
  constexpr size_t kLanes = 8;

  // Weights a decoder step reads: every decoder layer's matrices except the
  // cross-attention K/V projection (applied once per part, in encode).
  size_t weight_bytes = 0;
  for (const seamgen::DecoderLayerW& L : model.weights().dec)
    for (const seamgen::Linear* m : {&L.qkv, &L.self_out, &L.cross_q, &L.cross_out, &L.fc1, &L.fc2})
      weight_bytes += matrix_bytes(*m);
  auto step_bytes = [&](int pos) {
    return weight_bytes + static_cast<size_t>(c.n_dec_layers) * pos * 2 * d * sizeof(float);
  };

  // One Session filled to position 200: a step at pos reads slots 0..pos.
  const seamgen::Mesh mesh = mesh_with_vertices(200);
  const auto f = seamgen::part_features(mesh, c.n_points, 0);
  seamgen::Session s(model, 401);
  s.encode(f.input());
  for (int t = 0; t < kPositions[1]; ++t) s.forward(t == 0 ? -1 : 2 + t % 50, t == 0 ? -1 : t % 7, t);
  const std::vector<uint32_t> ids = {0, 1, 5, 6, 7, 8, 9, 10};
  std::vector<float> lg(ids.size());
  // kLanes sequences side by side, each lane filled to position 200.
  seamgen::Session sl(model, 401, kLanes);
  sl.encode(f.input());
  LaneRows rows = fill_lanes(sl, static_cast<int>(kLanes), kPositions[1]);
  auto &tok = rows.tok, &cpos = rows.cpos, &lane = rows.lane;

  std::vector<Piece> pieces;
  // [0, 2): decoder step at each position; [2, 4): dot over a buffer of that
  // step's bytes (read once per call, as engine_runner --bandwidth)
  for (int pos : kPositions)
    pieces.push_back({[&s, &ids, &lg, pos] {
                        const float* q = s.forward(2 + pos % 50, 3, pos);
                        s.logits(q, ids.data(), lg.data(), ids.size());
                        benchmark::DoNotOptimize(lg.data());
                      },
                      static_cast<double>(step_bytes(pos))});
  std::vector<std::vector<float>> bufs;
  for (int pos : kPositions) bufs.emplace_back((step_bytes(pos) / sizeof(float) + 31) / 32 * 32, 1.0f);
  for (const auto& b : bufs)
    pieces.push_back({[&b] {
                        const size_t half = b.size() / 2;
                        float v = k::dot(b.data(), b.data() + half, half);
                        benchmark::DoNotOptimize(v);
                      },
                      static_cast<double>(b.size() * sizeof(float))});
  // [4]: f32 FMA peak
  const size_t fma_iters = 4096;
  pieces.push_back({[fma_iters] {
                      float v = k::testing::fma_peak_loop(fma_iters);
                      benchmark::DoNotOptimize(v);
                    },
                    static_cast<double>(fma_iters) * 24 * k::testing::fma_lanes()});
  // [5, 5 + 2 * shapes): per decoder shape, gemv_rows with 8 rows, gemv
  struct Shape {
    size_t n, k;
    const char* name;
  };
  const Shape shapes[] = {{3 * d, d, "qkv"}, {d, d, "out, cross q"}, {dff, d, "fc1"}, {d, dff, "fc2"}};
  std::vector<std::shared_ptr<k::PackedMatrix>> mats;
  std::vector<std::vector<float>> xs, ys, biases;
  uint32_t seed = 1;
  for (const Shape& sh : shapes) {
    std::mt19937 gen(seed++);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<k::bf16> W(sh.n * sh.k);
    for (auto& w : W) w = k::f32_to_bf16(u(gen) * 0.1f);
    mats.push_back(std::make_shared<k::PackedMatrix>(k::PackedMatrix::pack(W.data(), sh.n, sh.k)));
    xs.emplace_back(kLanes * sh.k);
    for (float& x : xs.back()) x = u(gen);
    biases.emplace_back(sh.n);
    for (float& b : biases.back()) b = u(gen);
    ys.emplace_back(kLanes * sh.n);
  }
  const size_t first_gemv = pieces.size();
  for (size_t i = 0; i < std::size(shapes); ++i) {
    const double macs = static_cast<double>(shapes[i].n) * shapes[i].k;
    const k::PackedMatrix* P = mats[i].get();
    const float *X = xs[i].data(), *b = biases[i].data();
    float* Y = ys[i].data();
    pieces.push_back({[P, X, b, Y] { k::gemv_rows(P->panels(), X, b, Y, kLanes); }, macs * kLanes});
    pieces.push_back({[P, X, b, Y] { k::gemv(P->panels(), X, b, Y); }, macs});
  }
  // then per position: the kLanes-lane step and one lane's step (rows of
  // the same Session, forward_rows with m = 1)
  const size_t first_lanes = pieces.size();
  for (int pos : kPositions) {
    pieces.push_back({[&sl, &tok, &cpos, &lane, pos] {
                        benchmark::DoNotOptimize(sl.forward_rows(tok.data(), cpos.data(), lane.data(), kLanes, pos));
                      },
                      0});
    pieces.push_back({[&sl, &tok, &cpos, &lane, pos] {
                        benchmark::DoNotOptimize(sl.forward_rows(tok.data(), cpos.data(), lane.data(), 1, pos));
                      },
                      0});
  }

  // [first_cand, +4): best of K on whole parts, K = 1 and 8: the 50-vertex
  // cylinder, on which the eight samples mostly agree (the limit: it guards
  // that agreeing samples are forwarded as one row), and the bundled capsule,
  // on which they part early (printed).
  const size_t first_cand = pieces.size();
  const seamgen::Mesh small = mesh_with_vertices(50);
  const seamgen::GenerateOptions one = candidates_options(1), eight = candidates_options(8);
  for (const seamgen::Mesh* m : {&small, &capsule_mesh()})
    for (const seamgen::GenerateOptions* o : {&one, &eight})
      pieces.push_back({[&model, m, o] { benchmark::DoNotOptimize(seamgen::generate_seams(model, *m, *o)); }, 0});

  // Warm-up (clock ramp, first dispatch, lazy packing, page faults), then
  // calibrate, then the interleaved rounds.
  for (Piece& p : pieces) seconds_per_call(p.fn, calibrate(p.fn, 0.003, 1.5));
  for (Piece& p : pieces) p.iters = calibrate(p.fn, kBatchS, 1.5);
  for (int r = 0; r < kRounds; ++r)
    for (Piece& p : pieces) p.t.push_back(seconds_per_call(p.fn, p.iters));

  int failures = 0;
  std::printf("seamgen decode check: SIMD target %s, one thread; model %s\n  %s\n", k::simd_target(),
              model.label().c_str(), model.summary().c_str());
  std::printf("limits: step <= %.2fx its bandwidth bound; gemv_rows m=%zu >= %.2f of the f32 FMA peak; "
              "best of 8 <= %.2fx one sequence on the 50-vertex cylinder\n",
              max_bound_ratio, kLanes, min_rows_peak, max_candidates_ratio);
  std::printf("medians of %d interleaved rounds, thread CPU time, batches >= %.0f ms\n\n", kRounds, kBatchS * 1e3);
  std::printf("%-22s %9s %9s %9s %9s %7s\n", "decode step", "KiB read", "GB/s", "bound us", "step us", "ratio");
  for (size_t i = 0; i < 2; ++i) {
    const double bytes = pieces[i].work, gbs = pieces[2 + i].rate() / 1e9;
    const double bound = bytes / (gbs * 1e9), step = pieces[i].per_call(), ratio = step / bound;
    const bool ok = ratio <= max_bound_ratio;
    failures += ok ? 0 : 1;
    char name[32];
    std::snprintf(name, sizeof(name), "pos %d", kPositions[i]);
    std::printf("%-22s %9.0f %9.1f %9.1f %9.1f %6.2fx %s\n", name, bytes / 1024, gbs, bound * 1e6, step * 1e6,
                ratio, ok ? "ok" : "TOO SLOW");
  }
  const double peak = pieces[4].rate() / 1e9;
  std::printf("\nf32 FMA peak %.1f GMAC/s (%zu lanes)\n", peak, k::testing::fma_lanes());
  std::printf("%-22s %14s %18s\n", "bf16 gemv, n x k", "m=1 GMAC/s", "m=8 GMAC/s (peak)");
  for (size_t i = 0; i < std::size(shapes); ++i) {
    const double rows = pieces[first_gemv + 2 * i].rate() / 1e9, one = pieces[first_gemv + 2 * i + 1].rate() / 1e9;
    const bool ok = rows >= min_rows_peak * peak;
    failures += ok ? 0 : 1;
    char name[48];
    std::snprintf(name, sizeof(name), "%zux%zu (%s)", shapes[i].n, shapes[i].k, shapes[i].name);
    std::printf("%-22s %14.1f %11.1f (%3.0f%%) %s\n", name, one, rows, 100 * rows / peak, ok ? "ok" : "TOO SLOW");
  }
  std::printf("\n%-22s %12s %12s %14s\n", "forward_rows", "8 lanes us", "1 lane us", "8 / (8 x 1)");
  for (size_t i = 0; i < 2; ++i) {
    const double t8 = pieces[first_lanes + 2 * i].per_call(), t1 = pieces[first_lanes + 2 * i + 1].per_call();
    char name[32];
    std::snprintf(name, sizeof(name), "pos %d", kPositions[i]);
    std::printf("%-22s %12.1f %12.1f %13.2fx\n", name, t8 * 1e6, t1 * 1e6, t8 / (kLanes * t1));
  }
  std::printf("\n%-22s %12s %12s %14s\n", "best of K, whole part", "K = 1 ms", "K = 8 ms", "8 / 1");
  for (size_t i = 0; i < 2; ++i) {
    const double t1 = pieces[first_cand + 2 * i].per_call(), t8 = pieces[first_cand + 2 * i + 1].per_call();
    const bool limited = i == 0, ok = !limited || t8 <= max_candidates_ratio * t1;
    failures += ok ? 0 : 1;
    std::printf("%-22s %12.2f %12.2f %13.2fx %s\n", i == 0 ? "cylinder, 50 vertices" : "capsule (no limit)",
                t1 * 1e3, t8 * 1e3, t8 / t1, limited ? (ok ? "ok" : "TOO SLOW") : "");
  }
  if (failures) {
    std::printf("\nFAILED: %d limit(s) broken\n", failures);
    return 1;
  }
  std::printf("\nall within limits\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path, cue_path;
  if (const char* e = std::getenv("SEAMGEN_BENCH_MODEL")) path = e;
  if (const char* e = std::getenv("SEAMGEN_BENCH_CUE_MODEL")) cue_path = e;
  std::vector<char*> rest;
  std::string target;
  seamgen::ModelOptions mo;
  bool convert = false;
  bool decode_check = false;
  double max_bound_ratio = 2.5, min_rows_peak = 0.7, max_candidates_ratio = 3;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seamgen_decode_check") == 0) {
      decode_check = true;
    } else if (std::strncmp(argv[i], "--max_bound_ratio=", 18) == 0) {
      max_bound_ratio = std::atof(argv[i] + 18);
    } else if (std::strncmp(argv[i], "--min_rows_peak=", 16) == 0) {
      min_rows_peak = std::atof(argv[i] + 16);
    } else if (std::strncmp(argv[i], "--max_candidates_ratio=", 23) == 0) {
      max_candidates_ratio = std::atof(argv[i] + 23);
    } else if (std::strncmp(argv[i], "--model=", 8) == 0) {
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
  if (decode_check) return run_decode_check(max_bound_ratio, min_rows_peak, max_candidates_ratio);
  benchmark::AddCustomContext("simd_target", seamgen::kernels::simd_target());
  benchmark::AddCustomContext("threads", "1 (BM_EightParts: its argument)");
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
