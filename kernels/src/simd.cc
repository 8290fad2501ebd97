// Dispatched entry points of seamgen/kernels/kernels.h. This file is compiled
// once per Highway target (foreach_target.h); HWY_DYNAMIC_DISPATCH picks the
// best target the CPU supports at the first call.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/simd.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "seamgen/kernels/kernels.h"
#include "seamgen/kernels/ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace seamgen {
namespace kernels {
namespace HWY_NAMESPACE {

using BF = hwy::bfloat16_t;
inline const BF* AsHwy(const bf16* p) { return reinterpret_cast<const BF*>(p); }
static_assert(kPackW == kPackedPanel, "ops-inl.h and kernels.h panel widths differ");

float DotF32(const float* a, const float* b, size_t n) { return Dot(a, b, n); }

void GemvF32(const float* W, const float* x, const float* bias, float* y,
             size_t rows, size_t cols) {
  Gemv(W, x, bias, y, rows, cols);
}

void GemmF32(const float* X, const float* W, const float* bias, float* Y,
             size_t m, size_t k, size_t n, float* scratch) {
  Gemm(X, W, bias, Y, m, k, n, scratch);
}

void GemvTransT(const float* A, size_t lda, const float* x, float* y, size_t k,
                size_t n) {
  GemvTrans(A, lda, x, y, k, n);
}
void GemvPackedF32(const float* P, const float* x, const float* bias, float* y,
                   size_t n, size_t k) {
  GemvPacked(P, x, bias, y, n, k);
}
void GemvPackedBF16(const bf16* P, const float* x, const float* bias, float* y,
                    size_t n, size_t k) {
  GemvPackedPairs(reinterpret_cast<const uint16_t*>(P), x, bias, y, n, k);
}
void GemvRowsPackedBF16(const bf16* P, const float* X, const float* bias, float* Y,
                        size_t m, size_t n, size_t k) {
  GemvRowsPairs(reinterpret_cast<const uint16_t*>(P), X, bias, Y, m, n, k);
}
void GemmPackedF32(const float* X, const float* P, const float* bias, float* Y,
                   size_t m, size_t k, size_t n) {
  GemmPacked(X, P, bias, Y, m, k, n);
}

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
// vdpbf16ps (AVX512-BF16) register blocks for GemmPairs; only called after a
// run-time check of the CPU flag. kPanelVecs = 4 vectors of 16 columns.
// Intrinsics: Highway 1.0.3 has no avx512bf16 target; its bf16 ReorderWidenMulAccumulate is shifts + 2 FMAs.
#define SEAMGEN_BF16_DOT_ATTR \
  __attribute__((target("avx512f,avx512vl,avx512dq,avx512bw,avx512bf16")))
constexpr bool kHasBF16Dot = true;
static_assert(kPanelVecs == 4, "the vdpbf16ps block assumes 4 x 16 columns");

template <size_t kR>
SEAMGEN_BF16_DOT_ATTR HWY_INLINE void DotPairsRows(const uint32_t* HWY_RESTRICT Xb, size_t kp,
                                                   const uint32_t* HWY_RESTRICT Psub,
                                                   const float* HWY_RESTRICT bias,
                                                   float* HWY_RESTRICT Y, size_t n, size_t i0,
                                                   size_t jc, size_t cols) {
  __mmask16 mask[4];
  for (size_t v = 0; v < 4; ++v) {
    const size_t c0 = 16 * v;
    const size_t cnt = c0 >= cols ? 0 : HWY_MIN(16, cols - c0);
    mask[v] = static_cast<__mmask16>((1u << cnt) - 1u);
  }
  __m512 acc[kR][4];
  for (size_t v = 0; v < 4; ++v) {
    const __m512 b = bias != nullptr ? _mm512_maskz_loadu_ps(mask[v], bias + jc + 16 * v)
                                     : _mm512_setzero_ps();
    for (size_t r = 0; r < kR; ++r) acc[r][v] = b;
  }
  const uint32_t* HWY_RESTRICT xrow[kR];
  for (size_t r = 0; r < kR; ++r) xrow[r] = Xb + (i0 + r) * kp;
  for (size_t q = 0; q < kp; ++q) {
    __m512bh w[4];
    HWY_UNROLL(4)
    for (size_t v = 0; v < 4; ++v) {
      w[v] = reinterpret_cast<__m512bh>(_mm512_loadu_si512(Psub + q * kPackW + 16 * v));
    }
    HWY_UNROLL(6)
    for (size_t r = 0; r < kR; ++r) {
      const __m512bh x = reinterpret_cast<__m512bh>(_mm512_set1_epi32(static_cast<int>(xrow[r][q])));
      HWY_UNROLL(4)
      for (size_t v = 0; v < 4; ++v) acc[r][v] = _mm512_dpbf16_ps(acc[r][v], x, w[v]);
    }
  }
  for (size_t r = 0; r < kR; ++r) {
    float* HWY_RESTRICT yrow = Y + (i0 + r) * n + jc;
    for (size_t v = 0; v < 4; ++v) _mm512_mask_storeu_ps(yrow + 16 * v, mask[v], acc[r][v]);
  }
}

// Peak of vdpbf16ps: 24 independent accumulators, register-only.
SEAMGEN_BF16_DOT_ATTR float BF16DotPeakT(size_t iters) {
  constexpr size_t kChains = 24;
  __m512 a[kChains];
  for (size_t i = 0; i < kChains; ++i) a[i] = _mm512_set1_ps(0.001f * static_cast<float>(i));
  const __m512bh x = reinterpret_cast<__m512bh>(_mm512_set1_epi16(0x3F80));  // 1.0
  const __m512bh y = reinterpret_cast<__m512bh>(_mm512_set1_epi16(0x3380));  // 2^-24
  for (size_t it = 0; it < iters; ++it) {
    HWY_UNROLL(24)
    for (size_t i = 0; i < kChains; ++i) a[i] = _mm512_dpbf16_ps(a[i], x, y);
  }
  __m512 s = a[0];
  for (size_t i = 1; i < kChains; ++i) s = _mm512_add_ps(s, a[i]);
  return _mm512_reduce_add_ps(s);
}

// RowsToBF16Pairs with vcvtneps2bf16 (nearest even, as f32_to_bf16 except
// that f32 denormals become 0, which vdpbf16ps would flush anyway).
SEAMGEN_BF16_DOT_ATTR void RowsToPairsDot(const float* HWY_RESTRICT X, size_t m, size_t k,
                                          uint16_t* HWY_RESTRICT Xb) {
  const size_t kp2 = (k + 1) / 2 * 2;
  for (size_t i = 0; i < m; ++i) {
    const float* HWY_RESTRICT x = X + i * k;
    uint16_t* HWY_RESTRICT out = Xb + i * kp2;
    size_t p = 0;
    for (; p + 16 <= k; p += 16) {
      const __m256bh b = _mm512_cvtneps_pbh(_mm512_loadu_ps(x + p));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + p), reinterpret_cast<__m256i>(b));
    }
    if (p < k) {
      const __mmask16 mask = static_cast<__mmask16>((1u << (k - p)) - 1u);
      const __m256bh b = _mm512_cvtneps_pbh(_mm512_maskz_loadu_ps(mask, x + p));
      _mm256_mask_storeu_epi16(out + p, mask, reinterpret_cast<__m256i>(b));
    }
    if (kp2 > k) out[k] = 0;
  }
}

SEAMGEN_BF16_DOT_ATTR void GemmPairsDot(const uint32_t* Xb, const uint32_t* P, const float* bias,
                                        float* Y, size_t m, size_t kp, size_t n) {
  GemmPairs(Xb, P, bias, Y, m, kp, n, 64,
            [](auto tag, const uint32_t* x, size_t kpp, const uint32_t* ps, const float* b, float* y,
               size_t nn, size_t i, size_t jc, size_t cols) SEAMGEN_BF16_DOT_ATTR {
              DotPairsRows<decltype(tag)::value>(x, kpp, ps, b, y, nn, i, jc, cols);
            });
}
#else
constexpr bool kHasBF16Dot = false;
float BF16DotPeakT(size_t) { return 0.0f; }
#endif

// bf16-product GEMM: X rounded into pairs (scratch: m * 2 ceil(k / 2)
// uint16), then vdpbf16ps blocks (use_dot, AVX3 with the CPU flag) or the f32
// FMA blocks of every target.
void GemmPackedBF16T(const float* X, const bf16* pairs, const float* bias, float* Y, size_t m,
                     size_t k, size_t n, uint16_t* scratch, bool use_dot) {
  const size_t kp = (k + 1) / 2;
  const uint32_t* xb = reinterpret_cast<const uint32_t*>(scratch);
  const uint32_t* P = reinterpret_cast<const uint32_t*>(pairs);
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  if (use_dot) {
    RowsToPairsDot(X, m, k, scratch);
    GemmPairsDot(xb, P, bias, Y, m, kp, n);
    return;
  }
#endif
  (void)use_dot;
  RowsToBF16Pairs(X, m, k, scratch);
  const DF df;
  GemmPairs(xb, P, bias, Y, m, kp, n, kPanelVecs * hn::Lanes(df),
            [](auto tag, const uint32_t* x, size_t kpp, const uint32_t* ps, const float* b, float* y,
               size_t nn, size_t i, size_t jc, size_t cols) HWY_ATTR {
              GemmPairsRows<decltype(tag)::value>(x, kpp, ps, b, y, nn, i, jc, cols);
            });
}
void GemmPackedBF16EmuT(const float* X, const float* P, const float* bias, float* Y, size_t m, size_t k,
                        size_t n, float* scratch) {
  GemmPackedBF16Emu(X, P, bias, Y, m, k, n, scratch);
}
bool HasBF16DotT() { return kHasBF16Dot; }

// pack_pairs_t: rows 2q and 2q + 1 of B [k, n], one 64-column panel piece at
// a time, rounded as f32_to_bf16 (nearest even, NaN kept quiet) into 32-bit
// pairs (low half row 2q).
void PackPairsTT(const float* B, size_t k, size_t n, uint32_t* out) {
  const DF df;
  const hn::RebindToUnsigned<DF> du;
  const size_t L = hn::Lanes(df);
  const size_t kp = (k + 1) / 2, panels = (n + kPackedPanel - 1) / kPackedPanel;
  for (size_t j = 0; j < panels; ++j) {
    const size_t c0 = j * kPackedPanel, cols = HWY_MIN(kPackedPanel, n - c0);
    for (size_t q = 0; q < kp; ++q) {
      uint32_t* dst = out + (j * kp + q) * kPackedPanel;
      const float* r0 = B + (2 * q) * n + c0;
      const float* r1 = 2 * q + 1 < k ? B + (2 * q + 1) * n + c0 : nullptr;
      size_t c = 0;
      if (r1 != nullptr) {
        for (; c + L <= cols; c += L) {
          const auto lo = RoundToBF16Bits(df, hn::LoadU(df, r0 + c));
          const auto hi = RoundToBF16Bits(df, hn::LoadU(df, r1 + c));
          hn::StoreU(hn::Or(lo, hn::ShiftLeft<16>(hi)), du, dst + c);
        }
      }
      for (; c < cols; ++c)
        dst[c] = f32_to_bf16(r0[c]).bits | (r1 != nullptr ? uint32_t{f32_to_bf16(r1[c]).bits} << 16 : 0u);
      for (; c < kPackedPanel; ++c) dst[c] = 0;
    }
  }
}

float FmaPeakT(size_t iters) {
  const DF df;
  constexpr size_t kChains = 24;
  VF a[kChains];
  for (size_t i = 0; i < kChains; ++i) a[i] = hn::Set(df, 0.001f * static_cast<float>(i));
  const VF x = hn::Set(df, 0.999999f), y = hn::Set(df, 1e-7f);
  for (size_t it = 0; it < iters; ++it) {
    HWY_UNROLL(24)
    for (size_t i = 0; i < kChains; ++i) a[i] = hn::MulAdd(a[i], x, y);
  }
  VF s = a[0];
  for (size_t i = 1; i < kChains; ++i) s = hn::Add(s, a[i]);
  return ReduceSum(df, s);
}
size_t FmaLanesT() { return hn::Lanes(DF()); }

void SoftmaxT(float* x, size_t n) { Softmax(x, n); }
void LayerNormT(const float* x, const float* gamma, const float* beta, float eps,
                float* out, size_t n) {
  LayerNorm(x, gamma, beta, eps, out, n);
}
void SiLUT(const float* x, float* out, size_t n) { SiLU(x, out, n); }
void GeLUT(const float* x, float* out, size_t n) { GeLU(x, out, n); }
void AddT(const float* a, const float* b, float* out, size_t n) { Add(a, b, out, n); }
void RopeApplyT(float* x, size_t n_heads, size_t d_head, const float* c,
                const float* s, size_t pos) {
  RopeApply(x, n_heads, d_head, c, s, pos);
}
void SinCosFeaturesT(const float* Bt, size_t dim, size_t n_freq, const float* X, size_t m, float* out,
                     size_t out_stride) {
  SinCosFeatures(Bt, dim, n_freq, X, m, out, out_stride);
}
void SageMeanT(const float* X, const uint32_t* offsets, const uint32_t* indices,
               float* out, size_t n_rows, size_t w) {
  SageMean(X, offsets, indices, out, n_rows, w);
}
void GatherDotF32(const float* q, const float* K, const uint32_t* ids,
                  float* logits, size_t n_ids, size_t n_rows, size_t d) {
  GatherDot(q, K, ids, logits, n_ids, n_rows, d);
}
void GatherDotBF16(const float* q, const bf16* K, const uint32_t* ids,
                   float* logits, size_t n_ids, size_t n_rows, size_t d) {
  GatherDot(q, AsHwy(K), ids, logits, n_ids, n_rows, d);
}
const char* TargetNameT() { return hwy::TargetName(HWY_TARGET); }

// NOLINTNEXTLINE(google-readability-namespace-comments)
}  // namespace HWY_NAMESPACE
}  // namespace kernels
}  // namespace seamgen
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <hwy/aligned_allocator.h>

namespace seamgen {
namespace kernels {

HWY_EXPORT(DotF32);
HWY_EXPORT(GemvF32);
HWY_EXPORT(GemmF32);
HWY_EXPORT(GemvTransT);
HWY_EXPORT(GemvPackedF32);
HWY_EXPORT(GemvPackedBF16);
HWY_EXPORT(GemvRowsPackedBF16);
HWY_EXPORT(GemmPackedF32);
HWY_EXPORT(GemmPackedBF16T);
HWY_EXPORT(PackPairsTT);
HWY_EXPORT(GemmPackedBF16EmuT);
HWY_EXPORT(HasBF16DotT);
HWY_EXPORT(FmaPeakT);
HWY_EXPORT(FmaLanesT);
HWY_EXPORT(BF16DotPeakT);
HWY_EXPORT(SoftmaxT);
HWY_EXPORT(LayerNormT);
HWY_EXPORT(SiLUT);
HWY_EXPORT(GeLUT);
HWY_EXPORT(AddT);
HWY_EXPORT(RopeApplyT);
HWY_EXPORT(SinCosFeaturesT);
HWY_EXPORT(SageMeanT);
HWY_EXPORT(GatherDotF32);
HWY_EXPORT(GatherDotBF16);
HWY_EXPORT(TargetNameT);

float dot(const float* a, const float* b, size_t n) {
  return HWY_DYNAMIC_DISPATCH(DotF32)(a, b, n);
}
void gemv(const float* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols) {
  HWY_DYNAMIC_DISPATCH(GemvF32)(W, x, bias, y, rows, cols);
}
void gemv_trans(const float* A, size_t lda, const float* x, float* y, size_t k,
                size_t n) {
  if (n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemvTransT)(A, lda, x, y, k, n);
}

namespace {
// Per-thread scratch of n T, 64-byte aligned, one buffer per (T, kSlot),
// grown to the largest n seen and then reused (no allocation per call once
// warm).
template <typename T, int kSlot>
T* ThreadScratch(size_t n) {
  thread_local hwy::AlignedFreeUniquePtr<T[]> buf;
  thread_local size_t cap = 0;
  if (n > cap) {
    buf = hwy::AllocateAligned<T>(n);
    cap = n;
  }
  return buf.get();
}
// Packing panel for gemm: kGemmPanelMax * (k + 1) floats (see ops-inl.h).
float* GemmScratch(size_t k) { return ThreadScratch<float, 0>(64 * (k + 1)); }
// Products::kBF16's pairs of X: m * 2 ceil(k / 2) uint16.
uint16_t* PairScratch(size_t m, size_t k) { return ThreadScratch<uint16_t, 0>(m * ((k + 1) / 2 * 2) + 32); }
// The fast bf16-product form without vdpbf16ps: X rounded (m * k floats) and
// widened pairs.
float* RoundedXScratch(size_t n) { return ThreadScratch<float, 1>(n + 16); }
float* WidenedPairsScratch(size_t n) { return ThreadScratch<float, 2>(n + 16); }
bool g_bf16_dot_allowed = true;  // testing::use_bf16_dot
bool CpuHasBF16Dot() {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  static const bool has = __builtin_cpu_supports("avx512bf16");
  return has;
#else
  return false;
#endif
}
// vdpbf16ps now: allowed, on the CPU, and in the dispatched target's code.
bool DotNow() { return g_bf16_dot_allowed && CpuHasBF16Dot() && HWY_DYNAMIC_DISPATCH(HasBF16DotT)(); }
}  // namespace

void gemm(const float* X, const float* W, const float* bias, float* Y, size_t m,
          size_t k, size_t n) {
  if (m == 0 || n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemmF32)(X, W, bias, Y, m, k, n, GemmScratch(k));
}

// ------------------------------ PackedMatrix

namespace {
size_t panel_elems(size_t n, size_t k) {
  return (n + kPackedPanel - 1) / kPackedPanel * k * kPackedPanel;
}
void* alloc64(size_t bytes) {
  return ::operator new(bytes > 0 ? bytes : 64, std::align_val_t{64});
}
// Column j of W (row j of [n, k]) to its slot in the panels; `slot(c)` maps
// the column within the panel (0..63) to its position in a panel row.
// Only the last panel has padding to zero (every other slot is written).
// `convert` maps a source value to the stored type (bf16 widens exactly).
template <typename T, typename Slot, typename Convert>
void pack_panels(const T* W, size_t n, size_t k, decltype(Convert{}(T{}))* out, Slot slot, Convert convert) {
  using U = decltype(Convert{}(T{}));
  if (n % kPackedPanel != 0) {
    U* last = out + (n / kPackedPanel) * k * kPackedPanel;
    std::memset(static_cast<void*>(last), 0, k * kPackedPanel * sizeof(U));
  }
  for (size_t j = 0; j < n; ++j) {
    U* dst = out + (j / kPackedPanel) * k * kPackedPanel + slot(j % kPackedPanel);
    const T* src = W + j * k;
    for (size_t p = 0; p < k; ++p) dst[p * kPackedPanel] = convert(src[p]);
  }
}
struct Same {
  float operator()(float v) const { return v; }
  bf16 operator()(bf16 v) const { return v; }
};
struct Widen {
  float operator()(bf16 v) const { return bf16_to_f32(v); }
};
size_t slot_plain(size_t c) { return c; }
bf16 to_bf16(float v) { return f32_to_bf16(v); }
bf16 to_bf16(bf16 v) { return v; }
// 32-column halves, columns i and 16 + i side by side (kernels.h).
size_t slot_pairs(size_t c) {
  const size_t g = c / 32, r = c % 32;
  return g * 32 + (r < 16 ? 2 * r : 2 * (r - 16) + 1);
}

// PackedMatrix::pairs(): bf16 panels of [ceil(k / 2), 64] pairs (kernels.h),
// 64-byte aligned.
template <typename T>
void* pack_pairs(const T* W, size_t n, size_t k) {
  const size_t kp = (k + 1) / 2;
  const size_t elems = (n + kPackedPanel - 1) / kPackedPanel * kp * kPackedPanel * 2;
  void* out = alloc64(elems * sizeof(bf16));
  bf16* dst = static_cast<bf16*>(out);
  std::memset(static_cast<void*>(dst), 0, elems * sizeof(bf16));
  for (size_t j = 0; j < n; ++j) {
    bf16* col = dst + (j / kPackedPanel) * kp * kPackedPanel * 2 + 2 * (j % kPackedPanel);
    for (size_t p = 0; p < k; ++p) {
      const T v = W[j * k + p];
      col[(p / 2) * kPackedPanel * 2 + p % 2] = to_bf16(v);
    }
  }
  return out;
}

size_t layout_bytes(int layout, size_t n, size_t k) {
  if (layout == 0) return panel_elems(n, k) * sizeof(float);
  if (layout == 1) return panel_elems(n, k) * sizeof(bf16);
  return pairs_elems(n, k) * sizeof(bf16);
}

// Layout 0 (f32 panels), 1 (interleaved bf16 panels, bf16 sources only) or
// 2 (pairs) of W [n, k].
void* make_layout(const void* src, bool src_bf16, size_t n, size_t k, int layout) {
  const auto* wb = static_cast<const bf16*>(src);
  const auto* wf = static_cast<const float*>(src);
  void* out = nullptr;
  switch (layout) {
    case 0:
      out = alloc64(layout_bytes(0, n, k));
      if (src_bf16)
        pack_panels(wb, n, k, static_cast<float*>(out), slot_plain, Widen{});  // exact
      else
        pack_panels(wf, n, k, static_cast<float*>(out), slot_plain, Same{});
      return out;
    case 1:
      out = alloc64(layout_bytes(1, n, k));
      pack_panels(wb, n, k, static_cast<bf16*>(out), slot_pairs, Same{});
      return out;
    default:
      return src_bf16 ? pack_pairs(wb, n, k) : pack_pairs(wf, n, k);
  }
}
}  // namespace

struct PackedMatrix::Lazy {
  const void* src;
  std::once_flag once[3];
};

PackedMatrix PackedMatrix::pack(const float* W, size_t n, size_t k) {
  PackedMatrix m;
  m.n_ = n;
  m.k_ = k;
  m.layout_[kF32] = make_layout(W, false, n, k, kF32);
  m.layout_[kPairs] = make_layout(W, false, n, k, kPairs);
  return m;
}

PackedMatrix PackedMatrix::pack(const bf16* W, size_t n, size_t k) {
  PackedMatrix m;
  m.n_ = n;
  m.k_ = k;
  m.src_bf16_ = true;
  m.layout_[kB16] = make_layout(W, true, n, k, kB16);
  m.layout_[kF32] = make_layout(W, true, n, k, kF32);
  // Only vdpbf16ps reads a bf16 source's pairs (Products::kBF16 without it
  // uses f32()): a CPU without AVX512-BF16 skips a third of the packing.
  if (CpuHasBF16Dot()) m.layout_[kPairs] = make_layout(W, true, n, k, kPairs);
  return m;
}

PackedMatrix PackedMatrix::lazy(const void* W, size_t n, size_t k, bool src_bf16) {
  PackedMatrix m;
  m.n_ = n;
  m.k_ = k;
  m.src_bf16_ = src_bf16;
  m.lazy_ = new Lazy{W, {}};
  return m;
}

PackedMatrix PackedMatrix::pack_lazy(const float* W, size_t n, size_t k) { return lazy(W, n, k, false); }
PackedMatrix PackedMatrix::pack_lazy(const bf16* W, size_t n, size_t k) { return lazy(W, n, k, true); }

void PackedMatrix::borrow(int layout, const void* p) {
  if (!p) return;
  layout_[layout] = const_cast<void*>(p);
  borrowed_ |= 1u << layout;
}

PackedMatrix PackedMatrix::from_prepacked(const float* W, size_t n, size_t k, const float* f32, const bf16* pairs) {
  PackedMatrix m = pack_lazy(W, n, k);
  m.borrow(kF32, f32);
  m.borrow(kPairs, pairs);
  return m;
}

PackedMatrix PackedMatrix::from_prepacked(const bf16* W, size_t n, size_t k, const float* f32, const bf16* b16,
                                          const bf16* pairs) {
  PackedMatrix m = pack_lazy(W, n, k);
  m.borrow(kF32, f32);
  m.borrow(kB16, b16);
  m.borrow(kPairs, pairs);
  return m;
}

const void* PackedMatrix::get(int layout) const {
  if (borrowed_ & (1u << layout)) return layout_[layout].load(std::memory_order_relaxed);
  if (lazy_) {
    std::call_once(lazy_->once[layout], [&] {
      layout_[layout].store(make_layout(lazy_->src, src_bf16_, n_, k_, layout), std::memory_order_release);
    });
    return layout_[layout].load(std::memory_order_acquire);
  }
  return layout_[layout].load(std::memory_order_relaxed);
}

size_t PackedMatrix::bytes() const {
  size_t b = 0;
  for (int l = 0; l < 3; ++l)
    if (layout_[l].load(std::memory_order_acquire)) b += layout_bytes(l, n_, k_);
  return b;
}

void PackedMatrix::release() {
  for (int l = 0; l < 3; ++l) {
    void* p = layout_[l].exchange(nullptr);
    if (p && !(borrowed_ & (1u << l))) ::operator delete(p, std::align_val_t{64});
  }
  borrowed_ = 0;
  delete lazy_;
  lazy_ = nullptr;
}

void PackedMatrix::steal(PackedMatrix& o) {
  n_ = o.n_;
  k_ = o.k_;
  src_bf16_ = o.src_bf16_;
  borrowed_ = o.borrowed_;
  lazy_ = o.lazy_;
  for (int l = 0; l < 3; ++l) layout_[l].store(o.layout_[l].exchange(nullptr));
  o.lazy_ = nullptr;
  o.borrowed_ = 0;
  o.n_ = o.k_ = 0;
}

PackedMatrix::PackedMatrix(PackedMatrix&& o) noexcept { steal(o); }

PackedMatrix& PackedMatrix::operator=(PackedMatrix&& o) noexcept {
  if (this != &o) {
    release();
    steal(o);
  }
  return *this;
}

PackedMatrix::~PackedMatrix() { release(); }

namespace {
[[noreturn]] void missing_layout(const char* what) {
  std::fprintf(stderr, "seamgen::kernels: %s\n", what);
  std::abort();
}
// Products::kBF16 (kernels.h): vdpbf16ps on the pairs where DotNow(), else
// the f32-FMA form on the f32 panels of a bf16 source, the pairs of an f32
// source, or raw pairs widened to f32 panels.
void gemm_bf16_products(const float* X, const Panels& W, const float* bias, float* Y, size_t m) {
  const size_t n = W.n, k = W.k;
  const bool dot = DotNow();
  if (const PackedMatrix* M = W.packed) {
    if (!dot && M->is_bf16()) {  // f32() holds the bf16 weights exactly
      HWY_DYNAMIC_DISPATCH(GemmPackedBF16EmuT)(X, M->f32(), bias, Y, m, k, n, RoundedXScratch(m * k));
      return;
    }
    HWY_DYNAMIC_DISPATCH(GemmPackedBF16T)(X, M->pairs(), bias, Y, m, k, n, PairScratch(m, k), dot);
    return;
  }
  if (!W.pairs) missing_layout("gemm with Products::kBF16 needs the pairs layout (Panels::of_pairs)");
  if (!dot) {  // the pairs widened back to f32 panels, then the fast form
    const size_t kp = (k + 1) / 2, panels = (n + kPackedPanel - 1) / kPackedPanel;
    float* P = WidenedPairsScratch(panels * k * kPackedPanel);
    const uint32_t* src = reinterpret_cast<const uint32_t*>(W.pairs);
    for (size_t j = 0; j < panels; ++j)
      for (size_t q = 0; q < kp; ++q) {
        const uint32_t* row = src + (j * kp + q) * kPackedPanel;
        float* even = P + (j * k + 2 * q) * kPackedPanel;
        for (size_t c = 0; c < kPackedPanel; ++c) {
          const uint32_t lo = row[c] << 16, hi = row[c] & 0xFFFF0000u;
          std::memcpy(even + c, &lo, sizeof(float));
          if (2 * q + 1 < k) std::memcpy(even + kPackedPanel + c, &hi, sizeof(float));
        }
      }
    HWY_DYNAMIC_DISPATCH(GemmPackedBF16EmuT)(X, P, bias, Y, m, k, n, RoundedXScratch(m * k));
    return;
  }
  HWY_DYNAMIC_DISPATCH(GemmPackedBF16T)(X, W.pairs, bias, Y, m, k, n, PairScratch(m, k), dot);
}
}  // namespace

void gemv(const Panels& W, const float* x, const float* bias, float* y) {
  if (W.n == 0) return;
  if (W.packed && W.packed->is_bf16()) {
    HWY_DYNAMIC_DISPATCH(GemvPackedBF16)(W.packed->b16(), x, bias, y, W.n, W.k);
    return;
  }
  const float* P = W.packed ? W.packed->f32() : W.f32;
  if (!P) missing_layout("gemv needs f32 panels (Panels::of_f32) or a PackedMatrix");
  HWY_DYNAMIC_DISPATCH(GemvPackedF32)(P, x, bias, y, W.n, W.k);
}
void gemv_rows(const Panels& W, const float* X, const float* bias, float* Y, size_t m) {
  if (m == 0 || W.n == 0) return;
  if (W.packed && W.packed->is_bf16()) {
    HWY_DYNAMIC_DISPATCH(GemvRowsPackedBF16)(W.packed->b16(), X, bias, Y, m, W.n, W.k);
    return;
  }
  for (size_t i = 0; i < m; ++i) gemv(W, X + i * W.k, bias, Y + i * W.n);
}
void gemm(const float* X, const Panels& W, const float* bias, float* Y, size_t m, Products p) {
  if (m == 0 || W.n == 0) return;
  if (p == Products::kBF16) {
    gemm_bf16_products(X, W, bias, Y, m);
    return;
  }
  const float* P = W.packed ? W.packed->f32() : W.f32;
  if (!P) missing_layout("gemm with Products::kF32 needs f32 panels (Panels::of_f32) or a PackedMatrix");
  HWY_DYNAMIC_DISPATCH(GemmPackedF32)(X, P, bias, Y, m, W.k, W.n);
}
bool bf16_gemm_reads_pairs() { return DotNow(); }
size_t pairs_elems(size_t n, size_t k) {
  return (n + kPackedPanel - 1) / kPackedPanel * ((k + 1) / 2) * kPackedPanel * 2;
}
void pack_pairs_t(const float* B, size_t k, size_t n, bf16* out) {
  HWY_DYNAMIC_DISPATCH(PackPairsTT)(B, k, n, reinterpret_cast<uint32_t*>(out));
}
void softmax(float* x, size_t n) { HWY_DYNAMIC_DISPATCH(SoftmaxT)(x, n); }
void layer_norm(const float* x, const float* gamma, const float* beta, float eps,
                float* out, size_t n) {
  HWY_DYNAMIC_DISPATCH(LayerNormT)(x, gamma, beta, eps, out, n);
}
void silu(const float* x, float* out, size_t n) {
  HWY_DYNAMIC_DISPATCH(SiLUT)(x, out, n);
}
void gelu(const float* x, float* out, size_t n) {
  HWY_DYNAMIC_DISPATCH(GeLUT)(x, out, n);
}
void add(const float* a, const float* b, float* out, size_t n) {
  HWY_DYNAMIC_DISPATCH(AddT)(a, b, out, n);
}
void rope_apply(float* x, size_t n_heads, size_t d_head, const float* cos_table,
                const float* sin_table, size_t pos) {
  HWY_DYNAMIC_DISPATCH(RopeApplyT)(x, n_heads, d_head, cos_table, sin_table, pos);
}
void sincos_features(const float* Bt, size_t dim, size_t n_freq, const float* X, size_t m, float* out,
                     size_t out_stride) {
  HWY_DYNAMIC_DISPATCH(SinCosFeaturesT)(Bt, dim, n_freq, X, m, out, out_stride);
}
void sage_mean(const float* X, const uint32_t* offsets, const uint32_t* indices,
               float* out, size_t n_rows, size_t w) {
  HWY_DYNAMIC_DISPATCH(SageMeanT)(X, offsets, indices, out, n_rows, w);
}
void gather_dot(const float* q, const float* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d) {
  HWY_DYNAMIC_DISPATCH(GatherDotF32)(q, K, ids, logits, n_ids, n_rows, d);
}
void gather_dot(const float* q, const bf16* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d) {
  HWY_DYNAMIC_DISPATCH(GatherDotBF16)(q, K, ids, logits, n_ids, n_rows, d);
}

const char* simd_target() { return HWY_DYNAMIC_DISPATCH(TargetNameT)(); }

void rope_table(size_t max_pos, size_t d_head, float* cos_table,
                float* sin_table, double base) {
  const size_t h = d_head / 2;
  for (size_t i = 0; i < h; ++i) {
    const double inv_freq =
        std::pow(base, -2.0 * static_cast<double>(i) / static_cast<double>(d_head));
    for (size_t p = 0; p < max_pos; ++p) {
      const double a = static_cast<double>(p) * inv_freq;
      cos_table[p * h + i] = static_cast<float>(std::cos(a));
      sin_table[p * h + i] = static_cast<float>(std::sin(a));
    }
  }
}

namespace testing {
std::vector<int64_t> supported_targets() {
  // HWY_TARGETS here is the set this translation unit was compiled for.
  std::vector<int64_t> out;
  for (int64_t t = hwy::SupportedTargets() & HWY_TARGETS; t != 0; t &= t - 1) {
    out.push_back(t & ~(t - 1));
  }
  return out;  // lowest bit first == best target first on x86
}
const char* target_name(int64_t target) { return hwy::TargetName(target); }
void force_target(int64_t target) { hwy::SetSupportedTargetsForTest(target); }
bool bf16_dot_active() {
  return g_bf16_dot_allowed && CpuHasBF16Dot() && HWY_DYNAMIC_DISPATCH(HasBF16DotT)();
}
void use_bf16_dot(bool on) { g_bf16_dot_allowed = on; }
float fma_peak_loop(size_t iters) { return HWY_DYNAMIC_DISPATCH(FmaPeakT)(iters); }
size_t fma_lanes() { return HWY_DYNAMIC_DISPATCH(FmaLanesT)(); }
float bf16_dot_peak_loop(size_t iters) {
  return bf16_dot_active() ? HWY_DYNAMIC_DISPATCH(BF16DotPeakT)(iters) : 0.0f;
}
}  // namespace testing

}  // namespace kernels
}  // namespace seamgen
#endif  // HWY_ONCE
