// Kernel benchmarks: each seamgen kernel at the model's real shapes, the
// dispatched SIMD version next to its scalar reference (seamgen::kernels::ref,
// compiled with -fno-tree-vectorize -fno-tree-slp-vectorize and no -march, in
// its own translation unit; the SIMD code gets no -ffast-math either).
//
//   bench_kernels                         Google Benchmark run; 5 repetitions,
//                                         medians, then a SIMD/scalar table.
//   bench_kernels --seamgen_gemm_table    f32 FMA / vdpbf16ps peak measured in
//                                         process, then GMAC/s at the
//                                         encoder's shapes: the packed gemm,
//                                         f32 and bf16 products.
//   bench_kernels --seamgen_speedup_check [--min_ratio=3]
//                                         short self-timed pass (a few
//                                         seconds); exits 1 unless SIMD dot,
//                                         GEMV, gather-dot and the packed encoder
//                                         GEMM (f32, bf16 products) are >= 3x faster
//                                         than the scalar references timed in
//                                         the same run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "seamgen/kernels/kernels.h"
#include "self_timing.h"

namespace sk = seamgen::kernels;

namespace {

// ---------------------------------------------------------------------------
// Inputs for one shape, built once per benchmark.

std::vector<float> random_floats(size_t n, uint32_t seed, float lo = -1.0f,
                                 float hi = 1.0f) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = dist(gen);
  return v;
}

std::vector<sk::bf16> to_bf16(const std::vector<float>& v) {
  std::vector<sk::bf16> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = sk::f32_to_bf16(v[i]);
  return out;
}

// A kernel invocation at a fixed shape: simd and ref variants share inputs.
struct Case {
  std::string name;  // e.g. "gemv_packed_bf16_4dxd/d:256"
  std::function<void()> simd;
  std::function<void()> ref;
  double flops = 0;  // 2 per multiply-add (GEMV / GEMM), for the GFLOPS column
};

constexpr size_t kPointerVertices = 2000;  // rows of the pointer key matrix
constexpr size_t kCandidates = 8;          // candidate rows per step

// All cases. `core_only`: just the kernels the speedup check gates on.
std::vector<Case> make_cases(bool core_only) {
  std::vector<Case> cases;
  static float sink;  // dot results land here; DoNotOptimize keeps them
  for (size_t d : {128, 256, 512}) {
    const std::string ds = "/d:" + std::to_string(d);
    auto a = std::make_shared<std::vector<float>>(random_floats(d, 1));
    auto b = std::make_shared<std::vector<float>>(random_floats(d, 2));
    cases.push_back({"dot_f32" + ds,
                     [=] { benchmark::DoNotOptimize(sink = sk::dot(a->data(), b->data(), d)); },
                     [=] { benchmark::DoNotOptimize(sink = sk::ref::dot(a->data(), b->data(), d)); }});

    // GEMV 4d x d (FFN up projection), with bias.
    const size_t rows = 4 * d;
    auto W = std::make_shared<std::vector<float>>(random_floats(rows * d, 3));
    auto Wb = std::make_shared<std::vector<sk::bf16>>(to_bf16(*W));
    auto bias = std::make_shared<std::vector<float>>(random_floats(rows, 4));
    auto y = std::make_shared<std::vector<float>>(rows);
    cases.push_back({"gemv_f32_4dxd" + ds,
                     [=] { sk::gemv(W->data(), a->data(), bias->data(), y->data(), rows, d); },
                     [=] { sk::ref::gemv(W->data(), a->data(), bias->data(), y->data(), rows, d); },
                     2.0 * rows * d});
    // The same with the weights pre-packed (PackedMatrix, as the engine does).
    auto P = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(W->data(), rows, d));
    auto Pb = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(Wb->data(), rows, d));
    auto Pbt = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(Wb->data(), d, rows));
    auto P32t = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(W->data(), d, rows));
    cases.push_back({"gemv_packed_f32_4dxd" + ds,
                     [=] { sk::gemv(P->panels(), a->data(), bias->data(), y->data()); },
                     [=] { sk::ref::gemv(W->data(), a->data(), bias->data(), y->data(), rows, d); },
                     2.0 * rows * d});
    cases.push_back({"gemv_packed_bf16_4dxd" + ds,
                     [=] { sk::gemv(Pb->panels(), a->data(), bias->data(), y->data()); },
                     [=] { sk::ref::gemv(Wb->data(), a->data(), bias->data(), y->data(), rows, d); },
                     2.0 * rows * d});

    // Pointer gather-dot: 8 candidate rows of a [2000, d] key matrix.
    auto K = std::make_shared<std::vector<float>>(random_floats(kPointerVertices * d, 5));
    auto Kb = std::make_shared<std::vector<sk::bf16>>(to_bf16(*K));
    auto ids = std::make_shared<std::vector<uint32_t>>(kCandidates);
    {
      std::mt19937 gen(6);
      for (auto& id : *ids) id = gen() % kPointerVertices;
    }
    auto logits = std::make_shared<std::vector<float>>(kCandidates);
    cases.push_back({"gather_dot_f32_8rows" + ds,
                     [=] { sk::gather_dot(a->data(), K->data(), ids->data(), logits->data(), kCandidates, kPointerVertices, d); },
                     [=] { sk::ref::gather_dot(a->data(), K->data(), ids->data(), logits->data(), kCandidates, kPointerVertices, d); }});
    cases.push_back({"gather_dot_bf16_8rows" + ds,
                     [=] { sk::gather_dot(a->data(), Kb->data(), ids->data(), logits->data(), kCandidates, kPointerVertices, d); },
                     [=] { sk::ref::gather_dot(a->data(), Kb->data(), ids->data(), logits->data(), kCandidates, kPointerVertices, d); }});
    // Encoder GEMM at d = 128 (gated too): 256 rows, [d -> d], pre-packed
    // weights, f32 and bf16 products.
    if (d == 128) {
      const size_t m = 256;
      auto X = std::make_shared<std::vector<float>>(random_floats(m * d, 7));
      auto Y = std::make_shared<std::vector<float>>(m * d);
      auto Pq = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(W->data(), d, d));
      const std::string sh = "_256x" + std::to_string(d) + "x" + std::to_string(d) + ds;
      cases.push_back({"gemm_packed_f32" + sh,
                       [=] { sk::gemm(X->data(), Pq->panels(), bias->data(), Y->data(), m); },
                       [=] { sk::ref::gemm(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                       2.0 * m * d * d});
      cases.push_back({"gemm_packed_bf16prod" + sh,
                       [=] { sk::gemm(X->data(), Pq->panels(), bias->data(), Y->data(), m, sk::Products::kBF16); },
                       [=] { sk::ref::gemm_bf16_products(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                       2.0 * m * d * d});
    }
    if (core_only) continue;

    // GEMV d x 4d (FFN down).
    cases.push_back({"gemv_f32_dx4d" + ds,
                     [=] { sk::gemv(W->data(), y->data(), nullptr, a->data(), d, rows); },
                     [=] { sk::ref::gemv(W->data(), y->data(), nullptr, a->data(), d, rows); },
                     2.0 * rows * d});
    cases.push_back({"gemv_packed_bf16_dx4d" + ds,
                     [=] { sk::gemv(Pbt->panels(), y->data(), nullptr, a->data()); },
                     [=] { sk::ref::gemv(Wb->data(), y->data(), nullptr, a->data(), d, rows); },
                     2.0 * rows * d});
    cases.push_back({"gemv_packed_f32_dx4d" + ds,
                     [=] { sk::gemv(P32t->panels(), y->data(), nullptr, a->data()); },
                     [=] { sk::ref::gemv(W->data(), y->data(), nullptr, a->data(), d, rows); },
                     2.0 * rows * d});

    // Encoder GEMM: 256 rows, [d -> d].
    const size_t m = 256;
    auto X = std::make_shared<std::vector<float>>(random_floats(m * d, 7));
    auto Y = std::make_shared<std::vector<float>>(m * d);
    cases.push_back({"gemm_f32_256x" + std::to_string(d) + "x" + std::to_string(d) + ds,
                     [=] { sk::gemm(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                     [=] { sk::ref::gemm(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                     2.0 * m * d * d});
    // Pre-packed weights: the first d rows of W as a [d, d] matrix.
    auto Pq = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(W->data(), d, d));
    auto Pqb = std::make_shared<sk::PackedMatrix>(sk::PackedMatrix::pack(Wb->data(), d, d));
    if (d != 128) {  // d = 128: above, with the gated cases
      cases.push_back({"gemm_packed_f32_256x" + std::to_string(d) + "x" + std::to_string(d) + ds,
                       [=] { sk::gemm(X->data(), Pq->panels(), bias->data(), Y->data(), m); },
                       [=] { sk::ref::gemm(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                       2.0 * m * d * d});
      cases.push_back({"gemm_packed_bf16prod_256x" + std::to_string(d) + "x" + std::to_string(d) + ds,
                       [=] { sk::gemm(X->data(), Pq->panels(), bias->data(), Y->data(), m, sk::Products::kBF16); },
                       [=] { sk::ref::gemm_bf16_products(X->data(), W->data(), bias->data(), Y->data(), m, d, d); },
                       2.0 * m * d * d});
    }
    cases.push_back({"gemm_packed_bf16_256x" + std::to_string(d) + "x" + std::to_string(d) + ds,
                     [=] { sk::gemm(X->data(), Pqb->panels(), bias->data(), Y->data(), m); },
                     [=] { sk::ref::gemm(X->data(), Wb->data(), bias->data(), Y->data(), m, d, d); },
                     2.0 * m * d * d});
    // Encoder shapes at d = 128: 2000 vertex rows, d -> 4d (FFN up) and
    // 4d -> d (down).
    if (d == 128) {
      const size_t mv = 2000;
      auto Xv = std::make_shared<std::vector<float>>(random_floats(mv * rows, 15));
      auto Yv = std::make_shared<std::vector<float>>(mv * rows);
      const std::string sh = "_2000x" + std::to_string(d) + "x" + std::to_string(rows) + ds;
      const std::string sh2 = "_2000x" + std::to_string(rows) + "x" + std::to_string(d) + ds;
      cases.push_back({"gemm_f32" + sh,
                       [=] { sk::gemm(Xv->data(), W->data(), bias->data(), Yv->data(), mv, d, rows); },
                       [=] { sk::ref::gemm(Xv->data(), W->data(), bias->data(), Yv->data(), mv, d, rows); },
                       2.0 * mv * d * rows});
      cases.push_back({"gemm_packed_f32" + sh,
                       [=] { sk::gemm(Xv->data(), P->panels(), bias->data(), Yv->data(), mv); },
                       [=] { sk::ref::gemm(Xv->data(), W->data(), bias->data(), Yv->data(), mv, d, rows); },
                       2.0 * mv * d * rows});
      cases.push_back({"gemm_f32" + sh2,
                       [=] { sk::gemm(Xv->data(), W->data(), nullptr, Yv->data(), mv, rows, d); },
                       [=] { sk::ref::gemm(Xv->data(), W->data(), nullptr, Yv->data(), mv, rows, d); },
                       2.0 * mv * d * rows});
      cases.push_back({"gemm_packed_f32" + sh2,
                       [=] { sk::gemm(Xv->data(), P32t->panels(), nullptr, Yv->data(), mv); },
                       [=] { sk::ref::gemm(Xv->data(), W->data(), nullptr, Yv->data(), mv, rows, d); },
                       2.0 * mv * d * rows});
      cases.push_back({"gemm_packed_bf16prod" + sh,
                       [=] { sk::gemm(Xv->data(), P->panels(), bias->data(), Yv->data(), mv, sk::Products::kBF16); },
                       [=] { sk::ref::gemm_bf16_products(Xv->data(), W->data(), bias->data(), Yv->data(), mv, d, rows); },
                       2.0 * mv * d * rows});
      cases.push_back({"gemm_packed_bf16prod" + sh2,
                       [=] { sk::gemm(Xv->data(), P32t->panels(), nullptr, Yv->data(), mv, sk::Products::kBF16); },
                       [=] { sk::ref::gemm_bf16_products(Xv->data(), W->data(), nullptr, Yv->data(), mv, rows, d); },
                       2.0 * mv * d * rows});
    }

    // LayerNorm over d, SiLU / GELU over 4d, residual add over d.
    auto gamma = std::make_shared<std::vector<float>>(random_floats(d, 8, 0.5f, 1.5f));
    auto out = std::make_shared<std::vector<float>>(rows);
    cases.push_back({"layer_norm" + ds,
                     [=] { sk::layer_norm(a->data(), gamma->data(), b->data(), 1e-5f, out->data(), d); },
                     [=] { sk::ref::layer_norm(a->data(), gamma->data(), b->data(), 1e-5f, out->data(), d); }});
    auto h4 = std::make_shared<std::vector<float>>(random_floats(rows, 9, -6.0f, 6.0f));
    cases.push_back({"silu_4d" + ds,
                     [=] { sk::silu(h4->data(), out->data(), rows); },
                     [=] { sk::ref::silu(h4->data(), out->data(), rows); }});
    cases.push_back({"gelu_erf_4d" + ds,
                     [=] { sk::gelu(h4->data(), out->data(), rows); },
                     [=] { sk::ref::gelu(h4->data(), out->data(), rows); }});
    cases.push_back({"add" + ds,
                     [=] { sk::add(a->data(), b->data(), out->data(), d); },
                     [=] { sk::ref::add(a->data(), b->data(), out->data(), d); }});

    // RoPE on q of d = 8 heads * d/8, position 399.
    const size_t n_heads = 8, d_head = d / n_heads, max_pos = 400;
    auto cs = std::make_shared<std::vector<float>>(max_pos * d_head / 2);
    auto sn = std::make_shared<std::vector<float>>(max_pos * d_head / 2);
    sk::rope_table(max_pos, d_head, cs->data(), sn->data());
    cases.push_back({"rope_8heads" + ds,
                     [=] { sk::rope_apply(out->data(), n_heads, d_head, cs->data(), sn->data(), 399); },
                     [=] { sk::ref::rope_apply(out->data(), n_heads, d_head, cs->data(), sn->data(), 399); }});

    // GraphSAGE mean: 1000 vertices of width d, 6 neighbours each.
    const size_t nv = 1000, deg = 6;
    auto Xv = std::make_shared<std::vector<float>>(random_floats(nv * d, 10));
    auto Ov = std::make_shared<std::vector<float>>(nv * d);
    auto off = std::make_shared<std::vector<uint32_t>>(nv + 1);
    auto idx = std::make_shared<std::vector<uint32_t>>(nv * deg);
    {
      std::mt19937 gen(11);
      for (size_t i = 0; i <= nv; ++i) (*off)[i] = static_cast<uint32_t>(i * deg);
      for (auto& j : *idx) j = gen() % nv;
    }
    cases.push_back({"sage_mean_1000v_deg6" + ds,
                     [=] { sk::sage_mean(Xv->data(), off->data(), idx->data(), Ov->data(), nv, d); },
                     [=] { sk::ref::sage_mean(Xv->data(), off->data(), idx->data(), Ov->data(), nv, d); }});
  }
  if (core_only) return cases;

  // Attention softmax over the sequence length 400.
  {
    auto logits = std::make_shared<std::vector<float>>(random_floats(400, 12, -5.0f, 5.0f));
    auto work = std::make_shared<std::vector<float>>(400);
    cases.push_back({"softmax/n:400",
                     [=] { std::memcpy(work->data(), logits->data(), 400 * sizeof(float)); sk::softmax(work->data(), 400); },
                     [=] { std::memcpy(work->data(), logits->data(), 400 * sizeof(float)); sk::ref::softmax(work->data(), 400); }});
  }
  // The encoder's Fourier features (sincos_features): the 256 surface points,
  // 6 inputs (position, normal), 16 frequencies, rows of 2 * 16 + 6.
  {
    const size_t n_freq = 16, dim = 6, m = 256, stride = 2 * n_freq + dim;
    auto Bt = std::make_shared<std::vector<float>>(random_floats(dim * n_freq, 15, -12.0f, 12.0f));
    auto P = std::make_shared<std::vector<float>>(random_floats(m * dim, 16));
    auto F = std::make_shared<std::vector<float>>(m * stride);
    cases.push_back({"sincos_features_256pts/n_freq:16",
                     [=] { sk::sincos_features(Bt->data(), dim, n_freq, P->data(), m, F->data(), stride); },
                     [=] { sk::ref::sincos_features(Bt->data(), dim, n_freq, P->data(), m, F->data(), stride); }});
  }
  return cases;
}

// ---------------------------------------------------------------------------
// Google Benchmark mode, with a ratio table from the medians.

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // flops per call by kernel name (cases without one print no GFLOPS).
  explicit RatioReporter(std::map<std::string, double> flops) : flops_(std::move(flops)) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        medians_[r.run_name.function_name] = r.GetAdjustedCPUTime();
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nSIMD target %s; median CPU ns per call; speedup = ref / simd\n",
                sk::simd_target());
    std::printf("%-44s %12s %12s %8s %10s\n", "kernel", "simd_ns", "ref_ns", "speedup",
                "simd_GFLOPS");
    for (const auto& [name, t] : medians_) {
      const std::string prefix = "simd/";
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string kernel = name.substr(prefix.size());
      auto it = medians_.find("ref/" + kernel);
      if (it == medians_.end()) continue;
      const auto f = flops_.find(kernel);
      if (f != flops_.end() && f->second > 0) {
        std::printf("%-44s %12.1f %12.1f %7.1fx %10.1f\n", kernel.c_str(), t, it->second,
                    it->second / t, f->second / t);
      } else {
        std::printf("%-44s %12.1f %12.1f %7.1fx\n", kernel.c_str(), t, it->second,
                    it->second / t);
      }
    }
  }

 private:
  std::map<std::string, double> medians_;
  std::map<std::string, double> flops_;
};

int run_google_benchmark(int argc, char** argv) {
  static std::vector<Case> cases = make_cases(/*core_only=*/false);
  for (const Case& c : cases) {
    for (int is_ref = 0; is_ref < 2; ++is_ref) {
      const std::function<void()>* fn = is_ref ? &c.ref : &c.simd;
      benchmark::RegisterBenchmark(((is_ref ? "ref/" : "simd/") + c.name).c_str(),
                                   [fn](benchmark::State& state) {
                                     for (auto _ : state) {
                                       (*fn)();
                                       benchmark::ClobberMemory();
                                     }
                                   })
          ->Repetitions(5)
          ->ReportAggregatesOnly(true)
          ->Unit(benchmark::kNanosecond);
    }
  }
  benchmark::AddCustomContext("simd_target", sk::simd_target());
  benchmark::AddCustomContext("scalar_reference",
                              "separate TU, -O3 -fno-tree-vectorize -fno-tree-slp-vectorize, no -march");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::map<std::string, double> flops;
  for (const Case& c : cases) flops[c.name] = c.flops;
  RatioReporter reporter(std::move(flops));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

// ---------------------------------------------------------------------------
// Speedup check: interleaved simd/ref timings (thread CPU time), medians of 11
// batches of ~4 ms each, ratio threshold.

using seamgen_bench::calibrate;
using seamgen_bench::median;
using seamgen_bench::seconds_per_call;
using seamgen_bench::thread_seconds;

int run_speedup_check(double min_ratio) {
  const std::vector<Case> cases = make_cases(/*core_only=*/true);
  constexpr int kReps = 11;
  constexpr double kBatchS = 0.004;
  std::printf("seamgen kernel speedup check: SIMD target %s, threshold %.1fx\n",
              sk::simd_target(), min_ratio);
  std::printf("%-32s %12s %12s %8s\n", "kernel", "simd_ns", "ref_ns", "speedup");
  // Warm-up (clock ramp, first dispatch, page faults) before any timing.
  for (const Case& c : cases) {
    seconds_per_call(c.simd, calibrate(c.simd, 0.005));
    seconds_per_call(c.ref, calibrate(c.ref, 0.005));
  }
  int failures = 0;
  for (const Case& c : cases) {
    const size_t it_simd = calibrate(c.simd, kBatchS);
    const size_t it_ref = calibrate(c.ref, kBatchS);
    std::vector<double> ts, tr;
    for (int r = 0; r < kReps; ++r) {  // interleaved, so drift hits both
      ts.push_back(seconds_per_call(c.simd, it_simd));
      tr.push_back(seconds_per_call(c.ref, it_ref));
    }
    const double ms = median(ts), mr = median(tr), ratio = mr / ms;
    const bool ok = ratio >= min_ratio;
    failures += ok ? 0 : 1;
    std::printf("%-32s %12.1f %12.1f %7.1fx %s\n", c.name.c_str(), ms * 1e9, mr * 1e9,
                ratio, ok ? "ok" : "TOO SLOW");
  }
  if (failures) {
    std::printf("FAILED: %d kernel(s) below %.1fx of the scalar reference\n", failures,
                min_ratio);
    return 1;
  }
  std::printf("all SIMD kernels >= %.1fx scalar\n", min_ratio);
  return 0;
}

// GEMM efficiency table: the in-process f32 FMA peak (and vdpbf16ps peak),
// then the packed gemm, f32 and bf16 products (f32-FMA path and vdpbf16ps),
// at the encoder's shapes on bf16 weights, interleaved, thread CPU time,
// median of 7 batches.
int run_gemm_table() {
  auto peak = [](bool bf16) {
    const size_t iters = 2000000;
    std::vector<double> t;
    for (int r = 0; r < 7; ++r) {
      const double t0 = thread_seconds();
      const float v = bf16 ? sk::testing::bf16_dot_peak_loop(iters) : sk::testing::fma_peak_loop(iters);
      benchmark::DoNotOptimize(v);
      t.push_back(thread_seconds() - t0);
    }
    const double macs = bf16 ? iters * 24.0 * 32.0 : iters * 24.0 * sk::testing::fma_lanes();
    return macs / median(t) / 1e9;
  };
  const double peak_f32 = peak(false);
  const bool dot = sk::testing::bf16_dot_active();
  const double peak_bf16 = dot ? peak(true) : 0.0;
  std::printf("SIMD target %s; f32 FMA peak %.1f GMAC/s", sk::simd_target(), peak_f32);
  if (dot) std::printf("; vdpbf16ps peak %.1f GMAC/s", peak_bf16);
  std::printf(" (register-only loops, thread CPU time)\n");
  std::printf("%-16s %12s %12s %12s   GMAC/s (%% of the f32 peak)\n", "m x k x n", "f32",
              "bf16 fma", "bf16 dot");
  struct Shape { size_t m, k, n; };
  const Shape shapes[] = {{627, 38, 128},  {627, 128, 128}, {627, 128, 64}, {627, 64, 128},
                          {627, 256, 128}, {627, 128, 512}, {627, 512, 128}, {2000, 128, 512},
                          {2000, 512, 128}, {256, 38, 128}, {256, 128, 256}, {16, 128, 512}};
  for (const Shape& s : shapes) {
    const auto X = random_floats(s.m * s.k, 21);
    const auto W = random_floats(s.n * s.k, 22);
    const auto b = random_floats(s.n, 23);
    std::vector<float> Y(s.m * s.n);
    // bf16 weights, as the shipped model: the f32 path widens them, the
    // f32-FMA bf16 path takes its f32-panel form
    std::vector<sk::bf16> Wb(W.size());
    for (size_t i = 0; i < W.size(); ++i) Wb[i] = sk::f32_to_bf16(W[i]);
    const sk::PackedMatrix P = sk::PackedMatrix::pack(Wb.data(), s.n, s.k);
    const std::function<void()> fns[3] = {
        [&] { sk::gemm(X.data(), P.panels(), b.data(), Y.data(), s.m); },
        [&] { sk::testing::use_bf16_dot(false); sk::gemm(X.data(), P.panels(), b.data(), Y.data(), s.m, sk::Products::kBF16); },
        [&] { sk::testing::use_bf16_dot(true); sk::gemm(X.data(), P.panels(), b.data(), Y.data(), s.m, sk::Products::kBF16); }};
    const int n_fns = dot ? 3 : 2;
    size_t iters[3];
    for (int f = 0; f < n_fns; ++f) iters[f] = calibrate(fns[f], 0.01);
    std::vector<double> t[3];
    for (int r = 0; r < 7; ++r)
      for (int f = 0; f < n_fns; ++f) t[f].push_back(seconds_per_call(fns[f], iters[f]));
    char name[32];
    std::snprintf(name, sizeof(name), "%zux%zux%zu", s.m, s.k, s.n);
    std::printf("%-16s", name);
    const double macs = static_cast<double>(s.m) * s.k * s.n;
    for (int f = 0; f < n_fns; ++f) {
      const double g = macs / median(t[f]) / 1e9;
      std::printf(" %5.1f (%3.0f%%)", g, 100.0 * g / peak_f32);
    }
    std::printf("\n");
  }
  sk::testing::use_bf16_dot(true);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bool check = false;
  double min_ratio = 3.0;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seamgen_speedup_check") == 0) {
      check = true;
    } else if (std::strcmp(argv[i], "--seamgen_gemm_table") == 0) {
      return run_gemm_table();
    } else if (std::strncmp(argv[i], "--min_ratio=", 12) == 0) {
      min_ratio = std::atof(argv[i] + 12);
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (check) return run_speedup_check(min_ratio);
  int rest_argc = static_cast<int>(rest.size());
  return run_google_benchmark(rest_argc, rest.data());
}
