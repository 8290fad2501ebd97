// Per-target SIMD kernels (Highway). Include this from a translation unit that
// is compiled once per target via hwy/foreach_target.h, then call
// seamgen::kernels::HWY_NAMESPACE::Foo from code in the same namespace; this
// lets a whole forward pass be dispatched once. The dispatched, Highway-free
// API is seamgen/kernels/kernels.h; semantics are documented there.
//
// All loads and stores are unaligned; tails shorter than a vector go through
// a zero-padded stack buffer, so no kernel reads or writes past its inputs.

// Per-target include guard (toggled by foreach_target.h).
#if defined(SEAMGEN_KERNELS_OPS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SEAMGEN_KERNELS_OPS_INL_H_
#undef SEAMGEN_KERNELS_OPS_INL_H_
#else
#define SEAMGEN_KERNELS_OPS_INL_H_
#endif

#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

HWY_BEFORE_NAMESPACE();
namespace seamgen {
namespace kernels {
namespace HWY_NAMESPACE {

namespace hn = hwy::HWY_NAMESPACE;
using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;

// Largest vector of this target, in floats: size of tail buffers.
constexpr size_t kMaxLanesF = HWY_MAX_BYTES / sizeof(float);

// ------------------------------ Loads of float or bf16 as f32 vectors

HWY_INLINE VF LoadF32(DF df, const float* HWY_RESTRICT p) {
  return hn::LoadU(df, p);
}
HWY_INLINE VF LoadF32(DF df, const hwy::bfloat16_t* HWY_RESTRICT p) {
  const hn::Rebind<hwy::bfloat16_t, DF> dbf;
  return hn::PromoteTo(df, hn::LoadU(dbf, p));
}

HWY_INLINE float ToF32(float v) { return v; }
HWY_INLINE float ToF32(hwy::bfloat16_t v) { return hwy::F32FromBF16(v); }

// Loads the first `count` (< Lanes) elements, zero in the other lanes.
template <typename T>
HWY_INLINE VF LoadTailF32(DF df, const T* HWY_RESTRICT p, size_t count) {
  alignas(64) T buf[kMaxLanesF];
  memset(buf, 0, sizeof(buf));
  memcpy(buf, p, count * sizeof(T));
  return LoadF32(df, buf);
}

// Every caller passes count < Lanes. GCC 12 inlines this into the packed
// GEMVs and then reports the copy as reaching past buf (-Warray-bounds,
// -Wstringop-overread) on a length it fails to bound; it cannot.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wstringop-overread"
#endif
HWY_INLINE void StoreTail(DF df, VF v, float* HWY_RESTRICT p, size_t count) {
  alignas(64) float buf[kMaxLanesF];
  hn::Store(v, df, buf);
  memcpy(p, buf, count * sizeof(float));
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

HWY_INLINE float ReduceSum(DF df, VF v) {
  return hn::GetLane(hn::SumOfLanes(df, v));
}

// out[i] = f(x[i]) for i < n; out may alias x.
template <class Func>
HWY_INLINE void MapUnary(const float* x, float* out, size_t n, Func f) {
  const DF df;
  const size_t N = hn::Lanes(df);
  size_t i = 0;
  for (; i + N <= n; i += N) hn::StoreU(f(df, hn::LoadU(df, x + i)), df, out + i);
  if (i < n) StoreTail(df, f(df, LoadTailF32(df, x + i, n - i)), out + i, n - i);
}

// ------------------------------ Dot products

// sum_i a[i] * b[i], four accumulators.
template <typename T>
HWY_INLINE float Dot(const float* HWY_RESTRICT a, const T* HWY_RESTRICT b,
                     size_t n) {
  const DF df;
  const size_t N = hn::Lanes(df);
  VF s0 = hn::Zero(df), s1 = hn::Zero(df), s2 = hn::Zero(df),
     s3 = hn::Zero(df);
  size_t i = 0;
  for (; i + 4 * N <= n; i += 4 * N) {
    s0 = hn::MulAdd(hn::LoadU(df, a + i), LoadF32(df, b + i), s0);
    s1 = hn::MulAdd(hn::LoadU(df, a + i + N), LoadF32(df, b + i + N), s1);
    s2 = hn::MulAdd(hn::LoadU(df, a + i + 2 * N), LoadF32(df, b + i + 2 * N), s2);
    s3 = hn::MulAdd(hn::LoadU(df, a + i + 3 * N), LoadF32(df, b + i + 3 * N), s3);
  }
  for (; i + N <= n; i += N) {
    s0 = hn::MulAdd(hn::LoadU(df, a + i), LoadF32(df, b + i), s0);
  }
  if (i < n) {
    s1 = hn::MulAdd(LoadTailF32(df, a + i, n - i), LoadTailF32(df, b + i, n - i), s1);
  }
  return ReduceSum(df, hn::Add(hn::Add(s0, s1), hn::Add(s2, s3)));
}

// out[r] = dot(x, rows[r]) for kRows rows sharing each load of x; two
// accumulators per row hide FMA latency.
template <size_t kRows, typename T>
HWY_INLINE void DotRows(const float* HWY_RESTRICT x, const T* const* rows,
                        size_t n, float* HWY_RESTRICT out) {
  const DF df;
  const size_t N = hn::Lanes(df);
  VF acc0[kRows], acc1[kRows];
  for (size_t r = 0; r < kRows; ++r) {
    acc0[r] = hn::Zero(df);
    acc1[r] = hn::Zero(df);
  }
  size_t i = 0;
  for (; i + 2 * N <= n; i += 2 * N) {
    const VF x0 = hn::LoadU(df, x + i);
    const VF x1 = hn::LoadU(df, x + i + N);
    for (size_t r = 0; r < kRows; ++r) {
      acc0[r] = hn::MulAdd(x0, LoadF32(df, rows[r] + i), acc0[r]);
      acc1[r] = hn::MulAdd(x1, LoadF32(df, rows[r] + i + N), acc1[r]);
    }
  }
  if (i + N <= n) {
    const VF x0 = hn::LoadU(df, x + i);
    for (size_t r = 0; r < kRows; ++r) {
      acc0[r] = hn::MulAdd(x0, LoadF32(df, rows[r] + i), acc0[r]);
    }
    i += N;
  }
  if (i < n) {
    const VF x1 = LoadTailF32(df, x + i, n - i);
    for (size_t r = 0; r < kRows; ++r) {
      acc1[r] = hn::MulAdd(x1, LoadTailF32(df, rows[r] + i, n - i), acc1[r]);
    }
  }
  for (size_t r = 0; r < kRows; ++r) {
    out[r] = ReduceSum(df, hn::Add(acc0[r], acc1[r]));
  }
}

// y = W x (+ bias), W [rows, cols]; four rows per pass over x.
template <typename T>
HWY_INLINE void Gemv(const T* HWY_RESTRICT W, const float* HWY_RESTRICT x,
                     const float* HWY_RESTRICT bias, float* HWY_RESTRICT y,
                     size_t rows, size_t cols) {
  size_t r = 0;
  for (; r + 4 <= rows; r += 4) {
    const T* ptrs[4] = {W + r * cols, W + (r + 1) * cols, W + (r + 2) * cols,
                        W + (r + 3) * cols};
    DotRows<4>(x, ptrs, cols, y + r);
  }
  for (; r < rows; ++r) {
    const T* ptrs[1] = {W + r * cols};
    DotRows<1>(x, ptrs, cols, y + r);
  }
  if (bias != nullptr) {
    for (size_t i = 0; i < rows; ++i) y[i] += bias[i];
  }
}

// logits[k] = dot(q, K[ids[k]]); four candidate rows per pass over q.
template <typename T>
HWY_INLINE void GatherDot(const float* HWY_RESTRICT q, const T* HWY_RESTRICT K,
                          const uint32_t* HWY_RESTRICT ids,
                          float* HWY_RESTRICT logits, size_t n_ids,
                          size_t n_rows, size_t d) {
  size_t k = 0;
  for (; k + 4 <= n_ids; k += 4) {
    HWY_DASSERT(ids[k] < n_rows && ids[k + 1] < n_rows &&
                ids[k + 2] < n_rows && ids[k + 3] < n_rows);
    const T* ptrs[4] = {K + size_t{ids[k]} * d, K + size_t{ids[k + 1]} * d,
                        K + size_t{ids[k + 2]} * d, K + size_t{ids[k + 3]} * d};
    DotRows<4>(q, ptrs, d, logits + k);
  }
  for (; k < n_ids; ++k) {
    HWY_DASSERT(ids[k] < n_rows);
    const T* ptrs[1] = {K + size_t{ids[k]} * d};
    DotRows<1>(q, ptrs, d, logits + k);
  }
  (void)n_rows;
}

// ------------------------------ GEMM  Y = X W^T (+ bias)

// Columns of Y per packed panel: kPanelVecs vectors. Four rows of X times
// kPanelVecs vectors of accumulators must fit the register file.
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
constexpr size_t kPanelVecs = 4;
#else
constexpr size_t kPanelVecs = 2;
#endif
// Upper bound on panel width across targets (floats), for scratch sizing.
constexpr size_t kGemmPanelMax = 64;

// Computes Y[i, j0 + c] for rows [i0, i0 + kR) from the packed panel P
// ([k, panel] row-major, panel = kPanelVecs * Lanes), `cols` valid columns.
template <size_t kR>
HWY_INLINE void GemmPanelRows(const float* HWY_RESTRICT X, size_t k,
                              const float* HWY_RESTRICT P,
                              const float* HWY_RESTRICT bias_panel,
                              float* HWY_RESTRICT Y, size_t n, size_t i0,
                              size_t j0, size_t cols) {
  const DF df;
  const size_t N = hn::Lanes(df);
  const size_t panel = kPanelVecs * N;
  VF acc[kR][kPanelVecs];
  for (size_t v = 0; v < kPanelVecs; ++v) {
    const VF b = hn::Load(df, bias_panel + v * N);
    for (size_t r = 0; r < kR; ++r) acc[r][v] = b;
  }
  const float* xrow[kR];
  for (size_t r = 0; r < kR; ++r) xrow[r] = X + (i0 + r) * k;
  for (size_t p = 0; p < k; ++p) {
    VF w[kPanelVecs];
    for (size_t v = 0; v < kPanelVecs; ++v) {
      w[v] = hn::Load(df, P + p * panel + v * N);
    }
    for (size_t r = 0; r < kR; ++r) {
      const VF xv = hn::Set(df, xrow[r][p]);
      for (size_t v = 0; v < kPanelVecs; ++v) {
        acc[r][v] = hn::MulAdd(xv, w[v], acc[r][v]);
      }
    }
  }
  for (size_t r = 0; r < kR; ++r) {
    float* yrow = Y + (i0 + r) * n + j0;
    for (size_t v = 0; v < kPanelVecs; ++v) {
      const size_t c0 = v * N;
      if (c0 + N <= cols) {
        hn::StoreU(acc[r][v], df, yrow + c0);
      } else if (c0 < cols) {
        StoreTail(df, acc[r][v], yrow + c0, cols - c0);
      }
    }
  }
}

// scratch: kGemmPanelMax * (k + 1) floats, 64-byte aligned.
template <typename T>
HWY_INLINE void Gemm(const float* HWY_RESTRICT X, const T* HWY_RESTRICT W,
                     const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y,
                     size_t m, size_t k, size_t n, float* HWY_RESTRICT scratch) {
  const DF df;
  const size_t panel = kPanelVecs * hn::Lanes(df);
  float* HWY_RESTRICT bias_panel = scratch;
  float* HWY_RESTRICT P = scratch + kGemmPanelMax;
  for (size_t j0 = 0; j0 < n; j0 += panel) {
    const size_t cols = HWY_MIN(panel, n - j0);
    // Pack W[j0 .. j0+cols, :] transposed into P [k, panel], zero-padded.
    for (size_t c = 0; c < panel; ++c) {
      if (c < cols) {
        const T* wrow = W + (j0 + c) * k;
        for (size_t p = 0; p < k; ++p) P[p * panel + c] = ToF32(wrow[p]);
        bias_panel[c] = bias ? bias[j0 + c] : 0.0f;
      } else {
        for (size_t p = 0; p < k; ++p) P[p * panel + c] = 0.0f;
        bias_panel[c] = 0.0f;
      }
    }
    size_t i = 0;
    for (; i + 4 <= m; i += 4) GemmPanelRows<4>(X, k, P, bias_panel, Y, n, i, j0, cols);
    for (; i < m; ++i) GemmPanelRows<1>(X, k, P, bias_panel, Y, n, i, j0, cols);
  }
}

// ------------------------------ Pre-packed weights (PackedMatrix)
//
// P holds W [n, k] as [k, kPackW] column panels (see kernels.h): panel j
// starts at P + j * k * kPackW, and element (p, c) of it is W[j*kPackW + c, p].
// Both kernels walk a panel in sub-panels of whole vectors; kPackW is a
// multiple of every target's sub-panel width.
constexpr size_t kPackW = 64;
static_assert(kPackW % (4 * kMaxLanesF) == 0, "panel must hold whole sub-panels");

// `count` (<= Lanes) floats from p as a vector, zero past count.
HWY_INLINE VF LoadUpTo(DF df, const float* HWY_RESTRICT p, size_t count) {
  if (count >= hn::Lanes(df)) return hn::LoadU(df, p);
  return LoadTailF32(df, p, count);
}
HWY_INLINE void StoreUpTo(DF df, VF v, float* HWY_RESTRICT p, size_t count) {
  if (count >= hn::Lanes(df)) {
    hn::StoreU(v, df, p);
  } else {
    StoreTail(df, v, p, count);
  }
}

// One sub-panel of kV vectors at `base` (row stride kPackW): columns
// [c_out, c_out + cols) of y, cols <= kV * Lanes.
template <size_t kV, typename T>
HWY_INLINE void GemvPackedSub(const T* HWY_RESTRICT base, const float* HWY_RESTRICT x,
                              const float* HWY_RESTRICT bias, float* HWY_RESTRICT y,
                              size_t k, size_t c_out, size_t cols) {
  const DF df;
  const size_t N = hn::Lanes(df);
  VF a[kV], b[kV];
  for (size_t v = 0; v < kV; ++v) {
    a[v] = hn::Zero(df);
    b[v] = hn::Zero(df);
  }
  size_t p = 0;
  for (; p + 2 <= k; p += 2) {
    const VF x0 = hn::Set(df, x[p]);
    const VF x1 = hn::Set(df, x[p + 1]);
    const T* HWY_RESTRICT r0 = base + p * kPackW;
    const T* HWY_RESTRICT r1 = r0 + kPackW;
    for (size_t v = 0; v < kV; ++v) a[v] = hn::MulAdd(x0, LoadF32(df, r0 + v * N), a[v]);
    for (size_t v = 0; v < kV; ++v) b[v] = hn::MulAdd(x1, LoadF32(df, r1 + v * N), b[v]);
  }
  if (p < k) {
    const VF x0 = hn::Set(df, x[p]);
    const T* HWY_RESTRICT r0 = base + p * kPackW;
    for (size_t v = 0; v < kV; ++v) a[v] = hn::MulAdd(x0, LoadF32(df, r0 + v * N), a[v]);
  }
  for (size_t v = 0; v < kV; ++v) {
    const size_t c0 = v * N;
    if (c0 >= cols) break;
    const size_t cnt = cols - c0;
    VF r = hn::Add(a[v], b[v]);
    if (bias != nullptr) r = hn::Add(r, LoadUpTo(df, bias + c_out + c0, cnt));
    StoreUpTo(df, r, y + c_out + c0, cnt);
  }
}

// y = W x (+ bias): every output column of a sub-panel of kV vectors gets
// y[c] = sum_p x[p] W[c, p] by broadcasting x[p] against the packed row p,
// so no horizontal reduction. Even and odd p go to two accumulator sets
// (2 kV independent FMA chains), added at the end. A last, narrower
// sub-panel reads only the vectors that hold its columns (a growing key
// cache: the scores of the first positions).
template <typename T>
HWY_INLINE void GemvPacked(const T* HWY_RESTRICT P, const float* HWY_RESTRICT x,
                           const float* HWY_RESTRICT bias,
                           float* HWY_RESTRICT y, size_t n, size_t k) {
  const DF df;
  const size_t N = hn::Lanes(df);
  constexpr size_t kV = 4;
  const size_t sub = kV * N;
  for (size_t j0 = 0; j0 < n; j0 += kPackW) {
    const T* HWY_RESTRICT panel = P + (j0 / kPackW) * k * kPackW;
    const size_t pcols = HWY_MIN(kPackW, n - j0);
    for (size_t s = 0; s < pcols; s += sub) {
      const size_t cols = HWY_MIN(sub, pcols - s);
      const size_t vecs = (cols + N - 1) / N;
      if (vecs >= kV) GemvPackedSub<kV>(panel + s, x, bias, y, k, j0 + s, cols);
      else if (vecs == 3) GemvPackedSub<3>(panel + s, x, bias, y, k, j0 + s, cols);
      else if (vecs == 2) GemvPackedSub<2>(panel + s, x, bias, y, k, j0 + s, cols);
      else GemvPackedSub<1>(panel + s, x, bias, y, k, j0 + s, cols);
    }
  }
}

// y = W x (+ bias) for bf16 panels with interleaved 32-column halves
// (PackedMatrix::b16(), kernels.h): a 32-bit lane holds column i (low half)
// and column 16 + i (high half) of a half-row, so one load yields two f32
// vectors by a shift and a mask. A panel row is 64 / (2 N) such loads; load
// L covers columns lo(L) = 32 g + N q .. + N and lo(L) + 16 .. + N, with
// g = L / (16 / N), q = L % (16 / N). Blocks of kL loads (2 kL output
// vectors), even and odd p in separate accumulators.
HWY_INLINE void GemvPackedPairs(const uint16_t* HWY_RESTRICT P,
                                const float* HWY_RESTRICT x,
                                const float* HWY_RESTRICT bias,
                                float* HWY_RESTRICT y, size_t n, size_t k) {
  const DF df;
  const hn::RebindToUnsigned<DF> du;
  using VU = hn::Vec<decltype(du)>;
  const size_t N = hn::Lanes(df);
  constexpr size_t kL = 2;
  const size_t loads_per_half = 16 / N;      // loads per 32-column half-row
  const size_t loads_per_row = 2 * loads_per_half;
  constexpr size_t kRow32 = kPackW / 2;      // u32 lanes per panel row
  const VU hi_mask = hn::Set(du, 0xFFFF0000u);
  for (size_t j0 = 0; j0 < n; j0 += kPackW) {
    const uint32_t* HWY_RESTRICT panel =
        reinterpret_cast<const uint32_t*>(P + (j0 / kPackW) * k * kPackW);
    const size_t pcols = HWY_MIN(kPackW, n - j0);
    for (size_t L0 = 0; L0 < loads_per_row; L0 += kL) {
      size_t col[2 * kL];  // first output column (in the panel) per vector
      bool any = false;
      for (size_t l = 0; l < kL; ++l) {
        const size_t L = L0 + l;
        const size_t lo = 32 * (L / loads_per_half) + N * (L % loads_per_half);
        col[2 * l] = lo;
        col[2 * l + 1] = lo + 16;
        any = any || lo < pcols || lo + 16 < pcols;
      }
      if (!any) continue;
      VF a[2 * kL], b[2 * kL];
      for (size_t v = 0; v < 2 * kL; ++v) {
        a[v] = hn::Zero(df);
        b[v] = hn::Zero(df);
      }
      const uint32_t* HWY_RESTRICT base = panel + L0 * N;
      size_t p = 0;
      for (; p + 2 <= k; p += 2) {
        const VF x0 = hn::Set(df, x[p]);
        const VF x1 = hn::Set(df, x[p + 1]);
        const uint32_t* HWY_RESTRICT r0 = base + p * kRow32;
        const uint32_t* HWY_RESTRICT r1 = r0 + kRow32;
        for (size_t l = 0; l < kL; ++l) {
          const VU u0 = hn::LoadU(du, r0 + l * N);
          const VU u1 = hn::LoadU(du, r1 + l * N);
          a[2 * l] = hn::MulAdd(x0, hn::BitCast(df, hn::ShiftLeft<16>(u0)), a[2 * l]);
          a[2 * l + 1] = hn::MulAdd(x0, hn::BitCast(df, hn::And(u0, hi_mask)), a[2 * l + 1]);
          b[2 * l] = hn::MulAdd(x1, hn::BitCast(df, hn::ShiftLeft<16>(u1)), b[2 * l]);
          b[2 * l + 1] = hn::MulAdd(x1, hn::BitCast(df, hn::And(u1, hi_mask)), b[2 * l + 1]);
        }
      }
      if (p < k) {
        const VF x0 = hn::Set(df, x[p]);
        const uint32_t* HWY_RESTRICT r0 = base + p * kRow32;
        for (size_t l = 0; l < kL; ++l) {
          const VU u0 = hn::LoadU(du, r0 + l * N);
          a[2 * l] = hn::MulAdd(x0, hn::BitCast(df, hn::ShiftLeft<16>(u0)), a[2 * l]);
          a[2 * l + 1] = hn::MulAdd(x0, hn::BitCast(df, hn::And(u0, hi_mask)), a[2 * l + 1]);
        }
      }
      for (size_t v = 0; v < 2 * kL; ++v) {
        const size_t c0 = col[v];
        if (c0 >= pcols) continue;
        const size_t cnt = pcols - c0;
        VF r = hn::Add(a[v], b[v]);
        if (bias != nullptr) r = hn::Add(r, LoadUpTo(df, bias + j0 + c0, cnt));
        StoreUpTo(df, r, y + j0 + c0, cnt);
      }
    }
  }
}

// kR rows of Y = X W^T on one load column of the interleaved bf16 panels
// (GemvPackedPairs' layout): `base` is that load's first 32-bit lane in panel
// row 0; its two f32 vectors are output columns c0 and c0 + 16 of each row
// (cnt0 / cnt1 of them valid; cnt1 = 0: none). Each output vector keeps
// GemvPackedPairs' two FMA chains (even p into a, odd p into b, in p order,
// then a + b + bias), so row r equals the single-row GEMV bit for bit. The
// weights are widened once per p for all kR rows. Not inlined: inlined into
// GemvRowsPairs' row-count switch, GCC 12 spilled an accumulator of the
// smaller instantiations to the stack (a store-load chain per FMA, 2-3x
// slower).
template <size_t kR>
HWY_NOINLINE void GemvRowsPairsSub(const uint32_t* HWY_RESTRICT base, const float* HWY_RESTRICT X,
                                 size_t ldx, const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y,
                                 size_t ldy, size_t k, size_t c0, size_t cnt0, size_t cnt1) {
  const DF df;
  const hn::RebindToUnsigned<DF> du;
  using VU = hn::Vec<decltype(du)>;
  constexpr size_t kRow32 = kPackW / 2;
  const VU hi_mask = hn::Set(du, 0xFFFF0000u);
  VF a0[kR], a1[kR], b0[kR], b1[kR];
  for (size_t r = 0; r < kR; ++r) {
    a0[r] = hn::Zero(df);
    a1[r] = hn::Zero(df);
    b0[r] = hn::Zero(df);
    b1[r] = hn::Zero(df);
  }
  // Weight row p widened once, into the accumulators (c0, c1) of every row.
  auto step = [&](size_t p, VF* HWY_RESTRICT c0, VF* HWY_RESTRICT c1) HWY_ATTR {
    const VU u = hn::LoadU(du, base + p * kRow32);
    const VF w0 = hn::BitCast(df, hn::ShiftLeft<16>(u));
    const VF w1 = hn::BitCast(df, hn::And(u, hi_mask));
    for (size_t r = 0; r < kR; ++r) {
      const VF x = hn::Set(df, X[r * ldx + p]);
      c0[r] = hn::MulAdd(x, w0, c0[r]);
      c1[r] = hn::MulAdd(x, w1, c1[r]);
    }
  };
  size_t p = 0;
  for (; p + 2 <= k; p += 2) {
    step(p, a0, a1);
    step(p + 1, b0, b1);
  }
  if (p < k) step(p, a0, a1);
  for (size_t r = 0; r < kR; ++r) {
    VF s0 = hn::Add(a0[r], b0[r]);
    if (bias != nullptr) s0 = hn::Add(s0, LoadUpTo(df, bias + c0, cnt0));
    StoreUpTo(df, s0, Y + r * ldy + c0, cnt0);
    if (cnt1 == 0) continue;
    VF s1 = hn::Add(a1[r], b1[r]);
    if (bias != nullptr) s1 = hn::Add(s1, LoadUpTo(df, bias + c0 + 16, cnt1));
    StoreUpTo(df, s1, Y + r * ldy + c0 + 16, cnt1);
  }
}

// Y = X W^T (+ bias) for m rows of X [m, k] (Y [m, n]) on the interleaved
// bf16 panels: m GEMVs in one pass over the weights (a decoder step of m
// sequences side by side). Row i equals GemvPackedPairs(P, X + i k, ...)
// bit for bit. Per load column of a panel, rows go in groups of kRows
// (4 accumulators each, so 16-register targets take 3 rows and 32-register
// ones 6), the group's weights widened once per p and re-read from L1 by the
// next group.
HWY_INLINE void GemvRowsPairs(const uint16_t* HWY_RESTRICT P, const float* HWY_RESTRICT X,
                              const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y, size_t m,
                              size_t n, size_t k) {
  const DF df;
  const size_t N = hn::Lanes(df);
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  constexpr size_t kRows = 4;
#else
  constexpr size_t kRows = 3;
#endif
  const size_t loads_per_half = 16 / N;
  const size_t loads_per_row = 2 * loads_per_half;
  for (size_t j0 = 0; j0 < n; j0 += kPackW) {
    const uint32_t* HWY_RESTRICT panel =
        reinterpret_cast<const uint32_t*>(P + (j0 / kPackW) * k * kPackW);
    const size_t pcols = HWY_MIN(kPackW, n - j0);
    for (size_t L = 0; L < loads_per_row; ++L) {
      const size_t lo = 32 * (L / loads_per_half) + N * (L % loads_per_half);
      if (lo >= pcols) continue;
      const size_t cnt0 = pcols - lo;
      const size_t cnt1 = lo + 16 < pcols ? pcols - lo - 16 : 0;
      const uint32_t* HWY_RESTRICT base = panel + L * N;
      const float* b = bias != nullptr ? bias + j0 : nullptr;
      size_t i = 0;
      for (; i + kRows <= m; i += kRows)
        GemvRowsPairsSub<kRows>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1);
      switch (m - i) {
        case 5: GemvRowsPairsSub<5>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1); break;
        case 4: GemvRowsPairsSub<4>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1); break;
        case 3: GemvRowsPairsSub<3>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1); break;
        case 2: GemvRowsPairsSub<2>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1); break;
        case 1: GemvRowsPairsSub<1>(base, X + i * k, k, b, Y + i * n + j0, n, k, lo, cnt0, cnt1); break;
        default: break;
      }
    }
  }
}

// y[c0 .. c0 + kV N) of y = A^T x (see GemvTrans); `last` < N: only the first
// `last` columns of the final vector are valid when kTail (else all kV
// vectors are whole).
// Even and odd rows accumulate separately (2 kV independent FMA chains).
template <size_t kV, bool kTail = false>
HWY_INLINE void GemvTransBlock(const float* HWY_RESTRICT A, size_t lda,
                               const float* HWY_RESTRICT x,
                               float* HWY_RESTRICT y, size_t k, size_t c0,
                               size_t last) {
  const DF df;
  const size_t N = hn::Lanes(df);
  VF a[kV], b[kV];
  for (size_t v = 0; v < kV; ++v) {
    a[v] = hn::Zero(df);
    b[v] = hn::Zero(df);
  }
  auto load = [&](const float* row, size_t v) HWY_ATTR {
    return (kTail && v + 1 == kV) ? LoadTailF32(df, row + c0 + v * N, last)
                                      : hn::LoadU(df, row + c0 + v * N);
  };
  size_t p = 0;
  for (; p + 2 <= k; p += 2) {
    const VF x0 = hn::Set(df, x[p]);
    const VF x1 = hn::Set(df, x[p + 1]);
    const float* HWY_RESTRICT r0 = A + p * lda;
    const float* HWY_RESTRICT r1 = r0 + lda;
    for (size_t v = 0; v < kV; ++v) a[v] = hn::MulAdd(x0, load(r0, v), a[v]);
    for (size_t v = 0; v < kV; ++v) b[v] = hn::MulAdd(x1, load(r1, v), b[v]);
  }
  if (p < k) {
    const VF x0 = hn::Set(df, x[p]);
    const float* HWY_RESTRICT r0 = A + p * lda;
    for (size_t v = 0; v < kV; ++v) a[v] = hn::MulAdd(x0, load(r0, v), a[v]);
  }
  for (size_t v = 0; v < kV; ++v) {
    const VF r = hn::Add(a[v], b[v]);
    if (kTail && v + 1 == kV) {
      StoreTail(df, r, y + c0 + v * N, last);
    } else {
      hn::StoreU(r, df, y + c0 + v * N);
    }
  }
}

// y = A^T x, A [k, n] at row stride lda: column blocks of four vectors, then
// single vectors; a partial last vector is read as the whole vector ending at
// column n when n >= Lanes (it overlaps the previous block, whose columns it
// recomputes bit-identically), else through a zero-padded buffer.
HWY_INLINE void GemvTrans(const float* HWY_RESTRICT A, size_t lda,
                          const float* HWY_RESTRICT x, float* HWY_RESTRICT y,
                          size_t k, size_t n) {
  const DF df;
  const size_t N = hn::Lanes(df);
  size_t c = 0;
  for (; c + 4 * N <= n; c += 4 * N) GemvTransBlock<4>(A, lda, x, y, k, c, 0);
  for (; c + 2 * N <= n; c += 2 * N) GemvTransBlock<2>(A, lda, x, y, k, c, 0);
  for (; c + N <= n; c += N) GemvTransBlock<1>(A, lda, x, y, k, c, 0);
  if (c < n) {
    if (n >= N) {
      GemvTransBlock<1>(A, lda, x, y, k, n - N, 0);
    } else {
      GemvTransBlock<1, true>(A, lda, x, y, k, c, n - c);
    }
  }
}

// Rows [i0, i0 + kR) of Y for the sub-panel of kPanelVecs vectors at Psub
// (row stride kPackW), output columns [jc, jc + cols), cols > 0. k runs
// 0, 1, 2, ... or, with kPairOrder, in vdpbf16ps order 1, 0, 3, 2, ... (for
// odd k the last pair's missing odd term is a zero product, acc + 0).
template <size_t kR, bool kPairOrder = false, typename T>
HWY_INLINE void GemmPackedRows(const float* HWY_RESTRICT X, size_t k,
                               const T* HWY_RESTRICT Psub,
                               const float* HWY_RESTRICT bias,
                               float* HWY_RESTRICT Y, size_t n, size_t i0,
                               size_t jc, size_t cols) {
  const DF df;
  const size_t N = hn::Lanes(df);
  VF acc[kR][kPanelVecs];
  for (size_t v = 0; v < kPanelVecs; ++v) {
    const size_t c0 = v * N;
    const VF b = (bias != nullptr && c0 < cols) ? LoadUpTo(df, bias + jc + c0, cols - c0)
                                                : hn::Zero(df);
    for (size_t r = 0; r < kR; ++r) acc[r][v] = b;
  }
  const float* HWY_RESTRICT xrow[kR];
  for (size_t r = 0; r < kR; ++r) xrow[r] = X + (i0 + r) * k;
  auto step = [&](size_t p) HWY_ATTR {
    VF w[kPanelVecs];
    for (size_t v = 0; v < kPanelVecs; ++v) w[v] = LoadF32(df, Psub + p * kPackW + v * N);
    for (size_t r = 0; r < kR; ++r) {
      const VF xv = hn::Set(df, xrow[r][p]);
      for (size_t v = 0; v < kPanelVecs; ++v) acc[r][v] = hn::MulAdd(xv, w[v], acc[r][v]);
    }
  };
  if (kPairOrder) {
    size_t p = 0;
    for (; p + 2 <= k; p += 2) {
      step(p + 1);
      step(p);
    }
    if (p < k) {
      for (size_t r = 0; r < kR; ++r)
        for (size_t v = 0; v < kPanelVecs; ++v) acc[r][v] = hn::Add(acc[r][v], hn::Zero(df));
      step(p);
    }
  } else {
    for (size_t p = 0; p < k; ++p) step(p);
  }
  for (size_t r = 0; r < kR; ++r) {
    float* HWY_RESTRICT yrow = Y + (i0 + r) * n + jc;
    for (size_t v = 0; v < kPanelVecs; ++v) {
      const size_t c0 = v * N;
      if (c0 >= cols) break;
      StoreUpTo(df, acc[r][v], yrow + c0, cols - c0);
    }
  }
}

// Y = X W^T (+ bias) with W pre-packed: no packing, no scratch. Per
// sub-panel (k x kPanelVecs vectors of weights, L1/L2-resident), all rows of X
// in blocks of four.
template <bool kPairOrder = false, typename T>
HWY_INLINE void GemmPacked(const float* HWY_RESTRICT X, const T* HWY_RESTRICT P,
                           const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y,
                           size_t m, size_t k, size_t n) {
  const DF df;
  const size_t sub = kPanelVecs * hn::Lanes(df);
  for (size_t j0 = 0; j0 < n; j0 += kPackW) {
    const T* HWY_RESTRICT panel = P + (j0 / kPackW) * k * kPackW;
    const size_t pcols = HWY_MIN(kPackW, n - j0);
    for (size_t s = 0; s < pcols; s += sub) {
      const size_t cols = HWY_MIN(sub, pcols - s);
      size_t i = 0;
      for (; i + 4 <= m; i += 4) GemmPackedRows<4, kPairOrder>(X, k, panel + s, bias, Y, n, i, j0 + s, cols);
      for (; i < m; ++i) GemmPackedRows<1, kPairOrder>(X, k, panel + s, bias, Y, n, i, j0 + s, cols);
    }
  }
}

// Rows per register block of GemmPairs: kGemmRows rows x kPanelVecs vectors
// of accumulators plus kPanelVecs weight vectors and a broadcast (6 x 4 + 4 +
// 1 = 29 of AVX-512's 32 registers), so each weight load feeds kGemmRows
// multiply-adds. (The f32 GemmPacked keeps 4 rows: measured at 93-98% of the
// FMA peak, where 6 rows did not help.)
constexpr size_t kGemmRows = 6;

// body(RowsTag<rows>()) for rows in 1..kGemmRows: a register block of that
// many rows, its count a compile-time constant.
template <size_t kN>
struct RowsTag {
  static constexpr size_t value = kN;
};
template <class Body>
HWY_INLINE void ForRowBlock(size_t rows, const Body& body) {
  switch (rows) {
    case 6: body(RowsTag<6>()); break;
    case 5: body(RowsTag<5>()); break;
    case 4: body(RowsTag<4>()); break;
    case 3: body(RowsTag<3>()); break;
    case 2: body(RowsTag<2>()); break;
    default: body(RowsTag<1>()); break;
  }
}
static_assert(kGemmRows == 6, "ForRowBlock covers 1..6 rows");

// Rows of X per cache block of GemmPairs: about 96 KiB of X (L2) per
// block, which every 64-column panel of W then reuses.
HWY_INLINE size_t GemmChunkRows(size_t row_bytes) {
  const size_t rows = (96u << 10) / (row_bytes > 0 ? row_bytes : 1);
  return HWY_MAX(kGemmRows, rows / kGemmRows * kGemmRows);
}

// ------------------------------ bf16 products (gemm, Products::kBF16)
//
// Operands as 32-bit pairs of bf16 along k: activation row i is kp = ceil(k /
// 2) pairs (x[2q] low, x[2q + 1] high, 0 past k); the weights are
// PackedMatrix::pairs() panels, [kp, kPackW] pairs each.

// f32 -> bf16 bits, round to nearest even; NaN stays a (quiet) NaN.
HWY_INLINE hn::Vec<hn::RebindToUnsigned<DF>> RoundToBF16Bits(DF df, VF v) {
  const hn::RebindToUnsigned<DF> du;
  const auto u = hn::BitCast(du, v);
  const auto lsb = hn::And(hn::ShiftRight<16>(u), hn::Set(du, 1u));
  const auto r = hn::ShiftRight<16>(hn::Add(u, hn::Add(lsb, hn::Set(du, 0x7FFFu))));
  const auto nan = hn::ShiftRight<16>(hn::Or(u, hn::Set(du, 0x00400000u)));
  return hn::IfThenElse(hn::RebindMask(du, hn::IsNaN(v)), nan, r);
}

// Xb[i * 2 kp ..] = bf16(X[i, :]) zero-padded to 2 kp for m rows.
HWY_INLINE void RowsToBF16Pairs(const float* HWY_RESTRICT X, size_t m, size_t k,
                                uint16_t* HWY_RESTRICT Xb) {
  const DF df;
  const hn::Rebind<uint16_t, DF> du16;
  const hn::RebindToSigned<DF> di;
  const size_t N = hn::Lanes(df);
  const size_t kp2 = (k + 1) / 2 * 2;
  for (size_t i = 0; i < m; ++i) {
    const float* HWY_RESTRICT x = X + i * k;
    uint16_t* HWY_RESTRICT out = Xb + i * kp2;
    size_t p = 0;
    for (; p + N <= k; p += N) {
      const auto b = RoundToBF16Bits(df, hn::LoadU(df, x + p));
      hn::StoreU(hn::DemoteTo(du16, hn::BitCast(di, b)), du16, out + p);
    }
    if (p < k) {
      alignas(64) uint16_t buf[kMaxLanesF];
      const auto b = RoundToBF16Bits(df, LoadTailF32(df, x + p, k - p));
      hn::Store(hn::DemoteTo(du16, hn::BitCast(di, b)), du16, buf);
      memcpy(out + p, buf, (k - p) * sizeof(uint16_t));
    }
    if (kp2 > k) out[k] = 0;
  }
}

// Rows [i0, i0 + kR) of Y for the pair sub-panel of kPanelVecs vectors at
// Psub (row stride kPackW pairs), output columns [jc, jc + cols). f32 FMAs
// on the widened halves: the odd (high) product first, then the even (low)
// one, as vdpbf16ps.
template <size_t kR>
HWY_INLINE void GemmPairsRows(const uint32_t* HWY_RESTRICT Xb, size_t kp,
                              const uint32_t* HWY_RESTRICT Psub,
                              const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y,
                              size_t n, size_t i0, size_t jc, size_t cols) {
  const DF df;
  const hn::RebindToUnsigned<DF> du;
  const size_t N = hn::Lanes(df);
  const auto hi_mask = hn::Set(du, 0xFFFF0000u);
  VF acc[kR][kPanelVecs];
  for (size_t v = 0; v < kPanelVecs; ++v) {
    const size_t c0 = v * N;
    const VF b = (bias != nullptr && c0 < cols) ? LoadUpTo(df, bias + jc + c0, cols - c0)
                                                : hn::Zero(df);
    for (size_t r = 0; r < kR; ++r) acc[r][v] = b;
  }
  const uint32_t* HWY_RESTRICT xrow[kR];
  for (size_t r = 0; r < kR; ++r) xrow[r] = Xb + (i0 + r) * kp;
  for (size_t q = 0; q < kp; ++q) {
    VF we[kPanelVecs], wo[kPanelVecs];
    HWY_UNROLL(4)
    for (size_t v = 0; v < kPanelVecs; ++v) {
      const auto u = hn::LoadU(du, Psub + q * kPackW + v * N);
      we[v] = hn::BitCast(df, hn::ShiftLeft<16>(u));
      wo[v] = hn::BitCast(df, hn::And(u, hi_mask));
    }
    HWY_UNROLL(6)
    for (size_t r = 0; r < kR; ++r) {
      const uint32_t pair = xrow[r][q];
      const VF xe = hn::BitCast(df, hn::Set(du, pair << 16));
      const VF xo = hn::BitCast(df, hn::Set(du, pair & 0xFFFF0000u));
      HWY_UNROLL(4)
      for (size_t v = 0; v < kPanelVecs; ++v) {
        acc[r][v] = hn::MulAdd(xe, we[v], hn::MulAdd(xo, wo[v], acc[r][v]));
      }
    }
  }
  for (size_t r = 0; r < kR; ++r) {
    float* HWY_RESTRICT yrow = Y + (i0 + r) * n + jc;
    for (size_t v = 0; v < kPanelVecs; ++v) {
      const size_t c0 = v * N;
      if (c0 >= cols) break;
      StoreUpTo(df, acc[r][v], yrow + c0, cols - c0);
    }
  }
}

// Y = bf16(X) W^T (+ bias) from pairs Xb [m, kp] and pair panels P: X in
// chunks of GemmChunkRows rows; per chunk, every sub-panel of `sub` columns
// of W against the chunk's rows in register blocks of kGemmRows;
// rows_fn(tag, Xb, kp, Psub, bias, Y, n, i, jc, cols) computes one register
// block (GemmPairsRows or a vdpbf16ps version).
template <class RowsFn>
HWY_INLINE void GemmPairs(const uint32_t* HWY_RESTRICT Xb, const uint32_t* HWY_RESTRICT P,
                          const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y, size_t m,
                          size_t kp, size_t n, size_t sub, const RowsFn& rows_fn) {
  const size_t chunk = GemmChunkRows(kp * sizeof(uint32_t));
  for (size_t c0 = 0; c0 < m; c0 += chunk) {
    const size_t c1 = HWY_MIN(m, c0 + chunk);
    for (size_t j0 = 0; j0 < n; j0 += kPackW) {
      const uint32_t* HWY_RESTRICT panel = P + (j0 / kPackW) * kp * kPackW;
      const size_t pcols = HWY_MIN(kPackW, n - j0);
      for (size_t s = 0; s < pcols; s += sub) {
        const size_t cols = HWY_MIN(sub, pcols - s);
        for (size_t i = c0; i < c1; i += kGemmRows) {
          ForRowBlock(HWY_MIN(kGemmRows, c1 - i), [&](auto tag) HWY_ATTR {
            rows_fn(tag, Xb, kp, panel + s, bias, Y, n, i, j0 + s, cols);
          });
        }
      }
    }
  }
}

// ------------------------------ bf16 products in f32 FMAs, fast form
//
// The arithmetic of vdpbf16ps on a CPU without it, at the f32 GEMM rate, for
// weights whose f32 panels hold bf16 values exactly (PackedMatrix of a bf16
// source, or pairs widened back): X is rounded to bf16 once (denormals to
// zero, as vdpbf16ps reads them), and each pair of k is taken as vdpbf16ps
// does, the odd product added first, then the even one. Every product of two
// bf16 values is exact in f32, so an FMA adds it with the one rounding of
// the instruction's own step. (vdpbf16ps also flushes denormal weights and
// the denormal result of a step to zero; this form does not.)

// Xr[i, p] = bf16(X[i, p]) as f32, denormals flushed, for m rows of k.
HWY_INLINE void RowsToBF16F32(const float* HWY_RESTRICT X, size_t m, size_t k,
                              float* HWY_RESTRICT Xr) {
  const DF df;
  const size_t N = hn::Lanes(df);
  const VF tiny = hn::Set(df, 1.17549435e-38f);  // FLT_MIN
  auto round = [&](VF v) HWY_ATTR {
    const VF r = hn::BitCast(df, hn::ShiftLeft<16>(RoundToBF16Bits(df, v)));
    return hn::IfThenZeroElse(hn::Lt(hn::Abs(r), tiny), r);  // keeps NaN (Lt is false)
  };
  const size_t total = m * k;
  size_t i = 0;
  for (; i + N <= total; i += N) hn::StoreU(round(hn::LoadU(df, X + i)), df, Xr + i);
  if (i < total) StoreTail(df, round(LoadTailF32(df, X + i, total - i)), Xr + i, total - i);
}

// Y = bf16(X) W^T (+ bias) on f32 panels P of bf16-exact weights; scratch:
// m * k floats for the rounded X.
HWY_INLINE void GemmPackedBF16Emu(const float* HWY_RESTRICT X, const float* HWY_RESTRICT P,
                                  const float* HWY_RESTRICT bias, float* HWY_RESTRICT Y,
                                  size_t m, size_t k, size_t n, float* HWY_RESTRICT scratch) {
  RowsToBF16F32(X, m, k, scratch);
  GemmPacked<true>(scratch, P, bias, Y, m, k, n);
}

// ------------------------------ Elementwise

HWY_INLINE void Add(const float* a, const float* b, float* out, size_t n) {
  const DF df;
  const size_t N = hn::Lanes(df);
  size_t i = 0;
  for (; i + N <= n; i += N) {
    hn::StoreU(hn::Add(hn::LoadU(df, a + i), hn::LoadU(df, b + i)), df, out + i);
  }
  if (i < n) {
    StoreTail(df, hn::Add(LoadTailF32(df, a + i, n - i), LoadTailF32(df, b + i, n - i)),
              out + i, n - i);
  }
}

// x * sigmoid(x). exp argument clamped to 88 (float exp overflows above).
HWY_INLINE VF SiLUVec(DF df, VF x) {
  const VF e = hn::Exp(df, hn::Min(hn::Neg(x), hn::Set(df, 88.0f)));
  return hn::Div(x, hn::Add(hn::Set(df, 1.0f), e));
}

HWY_INLINE VF ErfVec(DF df, VF x) {
  // erf(x) = x P(x^2) / Q(x^2) on |x| <= 3.92, degree 5 over degree 5 (a
  // least-squares fit with max-error reweighting; |error| <= 4e-7 evaluated
  // in float32), and exactly +-1 beyond, where erf rounds to 1 in float32.
  const VF lim = hn::Set(df, 3.92f);
  const VF xc = hn::Min(hn::Max(x, hn::Neg(lim)), lim);
  const VF u = hn::Mul(xc, xc);
  VF p = hn::Set(df, 2.0379186480568023e-06f);
  p = hn::MulAdd(p, u, hn::Set(df, 0.0002872094337362796f));
  p = hn::MulAdd(p, u, hn::Set(df, 0.0038541974499821663f));
  p = hn::MulAdd(p, u, hn::Set(df, 0.05301695317029953f));
  p = hn::MulAdd(p, u, hn::Set(df, 0.1924280971288681f));
  p = hn::MulAdd(p, u, hn::Set(df, 1.128378987312317f));
  VF q = hn::Set(df, 3.80895689886529e-05f);
  q = hn::MulAdd(q, u, hn::Set(df, 0.00118478003423661f));
  q = hn::MulAdd(q, u, hn::Set(df, 0.01514393463730812f));
  q = hn::MulAdd(q, u, hn::Set(df, 0.11494655162096024f));
  q = hn::MulAdd(q, u, hn::Set(df, 0.5038667321205139f));
  q = hn::MulAdd(q, u, hn::Set(df, 1.0f));
  const VF y = hn::Div(hn::Mul(xc, p), q);
  return hn::IfThenElse(hn::Gt(hn::Abs(x), lim), hn::CopySignToAbs(hn::Set(df, 1.0f), x), y);
}

HWY_INLINE VF GeLUVec(DF df, VF x) {
  const VF half_x = hn::Mul(hn::Set(df, 0.5f), x);
  const VF erf = ErfVec(df, hn::Mul(x, hn::Set(df, 0.70710678118654752f)));
  return hn::MulAdd(half_x, erf, half_x);
}

HWY_INLINE void SiLU(const float* x, float* out, size_t n) {
  MapUnary(x, out, n, [](DF df, VF v) HWY_ATTR { return SiLUVec(df, v); });
}

HWY_INLINE void GeLU(const float* x, float* out, size_t n) {
  MapUnary(x, out, n, [](DF df, VF v) HWY_ATTR { return GeLUVec(df, v); });
}

// ------------------------------ Softmax, LayerNorm

HWY_INLINE void Softmax(float* x, size_t n) {
  if (n == 0) return;
  const DF df;
  const size_t N = hn::Lanes(df);
  // Max (tail padded with -inf via masking).
  VF vmax = hn::Set(df, -HUGE_VALF);
  size_t i = 0;
  for (; i + N <= n; i += N) vmax = hn::Max(vmax, hn::LoadU(df, x + i));
  if (i < n) {
    const VF t = LoadTailF32(df, x + i, n - i);
    vmax = hn::Max(vmax, hn::IfThenElse(hn::FirstN(df, n - i), t, vmax));
  }
  const float m = hn::GetLane(hn::MaxOfLanes(df, vmax));
  if (!(m > -HUGE_VALF)) {  // no finite entry (all -inf or NaN max)
    memset(x, 0, n * sizeof(float));
    return;
  }
  const VF vm = hn::Set(df, m);
  // exp(x - max) (Exp gives exactly 0 below -104, so -inf -> 0) and sum.
  VF vsum = hn::Zero(df);
  i = 0;
  for (; i + N <= n; i += N) {
    const VF e = hn::Exp(df, hn::Sub(hn::LoadU(df, x + i), vm));
    vsum = hn::Add(vsum, e);
    hn::StoreU(e, df, x + i);
  }
  if (i < n) {
    VF e = hn::Exp(df, hn::Sub(LoadTailF32(df, x + i, n - i), vm));
    e = hn::IfThenElseZero(hn::FirstN(df, n - i), e);
    vsum = hn::Add(vsum, e);
    StoreTail(df, e, x + i, n - i);
  }
  const VF inv = hn::Set(df, 1.0f / ReduceSum(df, vsum));
  MapUnary(x, x, n, [inv](DF, VF v) HWY_ATTR { return hn::Mul(v, inv); });
}

HWY_INLINE void LayerNorm(const float* x, const float* HWY_RESTRICT gamma,
                          const float* HWY_RESTRICT beta, float eps, float* out,
                          size_t n) {
  if (n == 0) return;
  const DF df;
  const size_t N = hn::Lanes(df);
  // Two passes: mean, then mean of squared deviations (tail lanes are 0 and
  // are masked out of the second sum).
  VF s = hn::Zero(df);
  size_t i = 0;
  for (; i + N <= n; i += N) s = hn::Add(s, hn::LoadU(df, x + i));
  if (i < n) s = hn::Add(s, LoadTailF32(df, x + i, n - i));
  const float mean = ReduceSum(df, s) / static_cast<float>(n);
  const VF vmean = hn::Set(df, mean);
  VF q = hn::Zero(df);
  i = 0;
  for (; i + N <= n; i += N) {
    const VF dlt = hn::Sub(hn::LoadU(df, x + i), vmean);
    q = hn::MulAdd(dlt, dlt, q);
  }
  if (i < n) {
    const VF dlt = hn::IfThenElseZero(
        hn::FirstN(df, n - i), hn::Sub(LoadTailF32(df, x + i, n - i), vmean));
    q = hn::MulAdd(dlt, dlt, q);
  }
  const float var = ReduceSum(df, q) / static_cast<float>(n);
  const VF inv = hn::Set(df, 1.0f / sqrtf(var + eps));
  i = 0;
  for (; i + N <= n; i += N) {
    const VF nrm = hn::Mul(hn::Sub(hn::LoadU(df, x + i), vmean), inv);
    hn::StoreU(hn::MulAdd(nrm, hn::LoadU(df, gamma + i), hn::LoadU(df, beta + i)), df, out + i);
  }
  if (i < n) {
    const size_t rem = n - i;
    const VF nrm = hn::Mul(hn::Sub(LoadTailF32(df, x + i, rem), vmean), inv);
    StoreTail(df, hn::MulAdd(nrm, LoadTailF32(df, gamma + i, rem), LoadTailF32(df, beta + i, rem)),
              out + i, rem);
  }
}

// ------------------------------ RoPE (rotate-half)

// Rotates pairs (i, i + h) for i in [i, h) in whole vectors of tag D; returns
// the first index not done.
template <class D>
HWY_INLINE size_t RopeSpan(D d, float* HWY_RESTRICT lo, float* HWY_RESTRICT hi,
                           const float* HWY_RESTRICT c,
                           const float* HWY_RESTRICT s, size_t i, size_t h) {
  const size_t N = hn::Lanes(d);
  for (; i + N <= h; i += N) {
    const auto a = hn::LoadU(d, lo + i), b = hn::LoadU(d, hi + i);
    const auto vc = hn::LoadU(d, c + i), vs = hn::LoadU(d, s + i);
    hn::StoreU(hn::NegMulAdd(b, vs, hn::Mul(a, vc)), d, lo + i);  // a c - b s
    hn::StoreU(hn::MulAdd(a, vs, hn::Mul(b, vc)), d, hi + i);     // b c + a s
  }
  return i;
}

// Head vectors are short (d_head / 2 = 6..64 floats), often under one
// AVX-512 vector: finish with 8- and 4-lane vectors, then scalar.
HWY_INLINE void RopeApply(float* HWY_RESTRICT x, size_t n_heads, size_t d_head,
                          const float* HWY_RESTRICT cos_table,
                          const float* HWY_RESTRICT sin_table, size_t pos) {
  const size_t h = d_head / 2;
  const float* HWY_RESTRICT c = cos_table + pos * h;
  const float* HWY_RESTRICT s = sin_table + pos * h;
  for (size_t head = 0; head < n_heads; ++head) {
    float* HWY_RESTRICT lo = x + head * d_head;
    float* HWY_RESTRICT hi = lo + h;
    size_t i = RopeSpan(DF(), lo, hi, c, s, 0, h);
    i = RopeSpan(hn::CappedTag<float, 8>(), lo, hi, c, s, i, h);
    i = RopeSpan(hn::CappedTag<float, 4>(), lo, hi, c, s, i, h);
    for (; i < h; ++i) {
      const float a = lo[i], b = hi[i];
      lo[i] = a * c[i] - b * s[i];
      hi[i] = b * c[i] + a * s[i];
    }
  }
}

// ------------------------------ Sine-cosine features

// Rows of sine-cosine features (kernels.h sincos_features): lanes over the
// frequencies; t summed left to right with separate multiply and add, as the
// scalar reference.
HWY_INLINE void SinCosFeatures(const float* HWY_RESTRICT Bt, size_t dim, size_t n_freq,
                               const float* HWY_RESTRICT X, size_t m, float* HWY_RESTRICT out,
                               size_t out_stride) {
  const DF df;
  const size_t N = hn::Lanes(df);
  for (size_t i = 0; i < m; ++i) {
    const float* HWY_RESTRICT x = X + i * dim;
    float* HWY_RESTRICT o = out + i * out_stride;
    for (size_t f = 0; f < n_freq; f += N) {
      const size_t cnt = HWY_MIN(N, n_freq - f);
      VF t = hn::Zero(df);
      for (size_t c = 0; c < dim; ++c) t = hn::Add(t, hn::Mul(hn::Set(df, x[c]), LoadUpTo(df, Bt + c * n_freq + f, cnt)));
      StoreUpTo(df, hn::Sin(df, t), o + f, cnt);
      StoreUpTo(df, hn::Cos(df, t), o + n_freq + f, cnt);
    }
  }
}

// ------------------------------ GraphSAGE mean aggregation

HWY_INLINE void SageMean(const float* HWY_RESTRICT X,
                         const uint32_t* HWY_RESTRICT offsets,
                         const uint32_t* HWY_RESTRICT indices,
                         float* HWY_RESTRICT out, size_t n_rows, size_t w) {
  const DF df;
  const size_t N = hn::Lanes(df);
  for (size_t i = 0; i < n_rows; ++i) {
    const uint32_t begin = offsets[i], end = offsets[i + 1];
    float* HWY_RESTRICT orow = out + i * w;
    const float scale = end > begin ? 1.0f / static_cast<float>(end - begin) : 0.0f;
    const VF vscale = hn::Set(df, scale);
    size_t c = 0;
    // Two vectors of columns at a time, summed over all neighbours.
    for (; c + 2 * N <= w; c += 2 * N) {
      VF a0 = hn::Zero(df), a1 = hn::Zero(df);
      for (uint32_t e = begin; e < end; ++e) {
        const float* HWY_RESTRICT src = X + size_t{indices[e]} * w + c;
        a0 = hn::Add(a0, hn::LoadU(df, src));
        a1 = hn::Add(a1, hn::LoadU(df, src + N));
      }
      hn::StoreU(hn::Mul(a0, vscale), df, orow + c);
      hn::StoreU(hn::Mul(a1, vscale), df, orow + c + N);
    }
    for (; c < w; c += N) {
      const size_t cnt = HWY_MIN(N, w - c);
      VF a0 = hn::Zero(df);
      for (uint32_t e = begin; e < end; ++e) {
        const float* HWY_RESTRICT src = X + size_t{indices[e]} * w + c;
        a0 = hn::Add(a0, cnt == N ? hn::LoadU(df, src) : LoadTailF32(df, src, cnt));
      }
      if (cnt == N) {
        hn::StoreU(hn::Mul(a0, vscale), df, orow + c);
      } else {
        StoreTail(df, hn::Mul(a0, vscale), orow + c, cnt);
      }
    }
  }
}

// NOLINTNEXTLINE(google-readability-namespace-comments)
}  // namespace HWY_NAMESPACE
}  // namespace kernels
}  // namespace seamgen
HWY_AFTER_NAMESPACE();

#endif  // SEAMGEN_KERNELS_OPS_INL_H_
