// Dispatched entry points of seamgen/kernels/kernels.h. This file is compiled
// once per Highway target (foreach_target.h); HWY_DYNAMIC_DISPATCH picks the
// best target the CPU supports at the first call.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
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
float DotBF16(const float* a, const bf16* b, size_t n) { return Dot(a, AsHwy(b), n); }

void GemvF32(const float* W, const float* x, const float* bias, float* y,
             size_t rows, size_t cols) {
  Gemv(W, x, bias, y, rows, cols);
}
void GemvBF16(const bf16* W, const float* x, const float* bias, float* y,
              size_t rows, size_t cols) {
  Gemv(AsHwy(W), x, bias, y, rows, cols);
}

void GemmF32(const float* X, const float* W, const float* bias, float* Y,
             size_t m, size_t k, size_t n, float* scratch) {
  Gemm(X, W, bias, Y, m, k, n, scratch);
}
void GemmBF16(const float* X, const bf16* W, const float* bias, float* Y,
              size_t m, size_t k, size_t n, float* scratch) {
  Gemm(X, AsHwy(W), bias, Y, m, k, n, scratch);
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
void GemmPackedF32(const float* X, const float* P, const float* bias, float* Y,
                   size_t m, size_t k, size_t n) {
  GemmPacked(X, P, bias, Y, m, k, n);
}

void SoftmaxT(float* x, size_t n) { Softmax(x, n); }
void LayerNormT(const float* x, const float* gamma, const float* beta, float eps,
                float* out, size_t n) {
  LayerNorm(x, gamma, beta, eps, out, n);
}
void SiLUT(const float* x, float* out, size_t n) { SiLU(x, out, n); }
void GeLUT(const float* x, float* out, size_t n) { GeLU(x, out, n); }
void AddT(const float* a, const float* b, float* out, size_t n) { Add(a, b, out, n); }
void AxpyT(float alpha, const float* x, float* y, size_t n) { Axpy(alpha, x, y, n); }
void RopeApplyT(float* x, size_t n_heads, size_t d_head, const float* c,
                const float* s, size_t pos) {
  RopeApply(x, n_heads, d_head, c, s, pos);
}
void FourierBatchT(const float* B, size_t n_freq, const float* X, float* out,
                   size_t m) {
  for (size_t i = 0; i < m; ++i) {
    FourierFeatures(B, n_freq, X + 3 * i, out + 2 * n_freq * i);
  }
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
HWY_EXPORT(DotBF16);
HWY_EXPORT(GemvF32);
HWY_EXPORT(GemvBF16);
HWY_EXPORT(GemmF32);
HWY_EXPORT(GemmBF16);
HWY_EXPORT(GemvTransT);
HWY_EXPORT(GemvPackedF32);
HWY_EXPORT(GemvPackedBF16);
HWY_EXPORT(GemmPackedF32);
HWY_EXPORT(SoftmaxT);
HWY_EXPORT(LayerNormT);
HWY_EXPORT(SiLUT);
HWY_EXPORT(GeLUT);
HWY_EXPORT(AddT);
HWY_EXPORT(AxpyT);
HWY_EXPORT(RopeApplyT);
HWY_EXPORT(FourierBatchT);
HWY_EXPORT(SageMeanT);
HWY_EXPORT(GatherDotF32);
HWY_EXPORT(GatherDotBF16);
HWY_EXPORT(TargetNameT);

float dot(const float* a, const float* b, size_t n) {
  return HWY_DYNAMIC_DISPATCH(DotF32)(a, b, n);
}
float dot(const float* a, const bf16* b, size_t n) {
  return HWY_DYNAMIC_DISPATCH(DotBF16)(a, b, n);
}
void gemv(const float* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols) {
  HWY_DYNAMIC_DISPATCH(GemvF32)(W, x, bias, y, rows, cols);
}
void gemv(const bf16* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols) {
  HWY_DYNAMIC_DISPATCH(GemvBF16)(W, x, bias, y, rows, cols);
}
void gemv_trans(const float* A, size_t lda, const float* x, float* y, size_t k,
                size_t n) {
  if (n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemvTransT)(A, lda, x, y, k, n);
}

namespace {
// Packing panel for gemm: kGemmPanelMax * (k + 1) floats (see ops-inl.h), one
// per thread, grown to the largest k seen and then reused (no allocation per
// call once warm).
float* GemmScratch(size_t k) {
  thread_local hwy::AlignedFreeUniquePtr<float[]> buf;
  thread_local size_t cap = 0;
  const size_t need = 64 * (k + 1);
  if (need > cap) {
    buf = hwy::AllocateAligned<float>(need);
    cap = need;
  }
  return buf.get();
}
}  // namespace

void gemm(const float* X, const float* W, const float* bias, float* Y, size_t m,
          size_t k, size_t n) {
  if (m == 0 || n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemmF32)(X, W, bias, Y, m, k, n, GemmScratch(k));
}
void gemm(const float* X, const bf16* W, const float* bias, float* Y, size_t m,
          size_t k, size_t n) {
  if (m == 0 || n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemmBF16)(X, W, bias, Y, m, k, n, GemmScratch(k));
}

// ------------------------------ PackedMatrix

void PackedMatrix::Free::operator()(void* p) const {
  ::operator delete(p, std::align_val_t{64});
}

namespace {
size_t panel_elems(size_t n, size_t k) {
  return (n + kPackedPanel - 1) / kPackedPanel * k * kPackedPanel;
}
void* alloc64(size_t bytes) {
  return ::operator new(bytes > 0 ? bytes : 64, std::align_val_t{64});
}
// Column j of W (row j of [n, k]) to its slot in the panels; `slot(c)` maps
// the column within the panel (0..63) to its position in a panel row.
template <typename T, typename Slot>
void pack_panels(const T* W, size_t n, size_t k, T* out, Slot slot) {
  std::memset(static_cast<void*>(out), 0, panel_elems(n, k) * sizeof(T));
  for (size_t j = 0; j < n; ++j) {
    T* dst = out + (j / kPackedPanel) * k * kPackedPanel + slot(j % kPackedPanel);
    const T* src = W + j * k;
    for (size_t p = 0; p < k; ++p) dst[p * kPackedPanel] = src[p];
  }
}
size_t slot_plain(size_t c) { return c; }
// 32-column halves, columns i and 16 + i side by side (kernels.h).
size_t slot_pairs(size_t c) {
  const size_t g = c / 32, r = c % 32;
  return g * 32 + (r < 16 ? 2 * r : 2 * (r - 16) + 1);
}
}  // namespace

PackedMatrix PackedMatrix::pack(const float* W, size_t n, size_t k) {
  PackedMatrix m;
  m.n_ = n;
  m.k_ = k;
  m.bytes_ = panel_elems(n, k) * sizeof(float);
  m.f32_.reset(alloc64(m.bytes_));
  pack_panels(W, n, k, static_cast<float*>(m.f32_.get()), slot_plain);
  return m;
}

PackedMatrix PackedMatrix::pack(const bf16* W, size_t n, size_t k) {
  PackedMatrix m;
  m.n_ = n;
  m.k_ = k;
  const size_t elems = panel_elems(n, k);
  m.bytes_ = elems * (sizeof(float) + sizeof(bf16));
  m.b16_.reset(alloc64(elems * sizeof(bf16)));
  pack_panels(W, n, k, static_cast<bf16*>(m.b16_.get()), slot_pairs);
  // f32 panels: widen (exact), same plain layout as an f32 source.
  std::vector<float> wide(n * k);
  for (size_t i = 0; i < n * k; ++i) wide[i] = bf16_to_f32(W[i]);
  m.f32_.reset(alloc64(elems * sizeof(float)));
  pack_panels(wide.data(), n, k, static_cast<float*>(m.f32_.get()), slot_plain);
  return m;
}

void gemv_packed(const PackedMatrix& W, const float* x, const float* bias, float* y) {
  if (W.rows() == 0) return;
  if (W.is_bf16()) {
    HWY_DYNAMIC_DISPATCH(GemvPackedBF16)(W.b16(), x, bias, y, W.rows(), W.cols());
  } else {
    HWY_DYNAMIC_DISPATCH(GemvPackedF32)(W.f32(), x, bias, y, W.rows(), W.cols());
  }
}
void gemv_panels(const float* P, size_t n, size_t k, const float* x, const float* bias,
                 float* y) {
  if (n == 0) return;
  HWY_DYNAMIC_DISPATCH(GemvPackedF32)(P, x, bias, y, n, k);
}
void gemm_packed(const float* X, const PackedMatrix& W, const float* bias, float* Y,
                 size_t m) {
  if (m == 0 || W.rows() == 0) return;
  HWY_DYNAMIC_DISPATCH(GemmPackedF32)(X, W.f32(), bias, Y, m, W.cols(), W.rows());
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
void axpy(float alpha, const float* x, float* y, size_t n) {
  HWY_DYNAMIC_DISPATCH(AxpyT)(alpha, x, y, n);
}
void rope_apply(float* x, size_t n_heads, size_t d_head, const float* cos_table,
                const float* sin_table, size_t pos) {
  HWY_DYNAMIC_DISPATCH(RopeApplyT)(x, n_heads, d_head, cos_table, sin_table, pos);
}
void fourier_features(const float* B, size_t n_freq, const float* x, float* out) {
  HWY_DYNAMIC_DISPATCH(FourierBatchT)(B, n_freq, x, out, 1);
}
void fourier_features_batch(const float* B, size_t n_freq, const float* X,
                            float* out, size_t m) {
  HWY_DYNAMIC_DISPATCH(FourierBatchT)(B, n_freq, X, out, m);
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
}  // namespace testing

}  // namespace kernels
}  // namespace seamgen
#endif  // HWY_ONCE
