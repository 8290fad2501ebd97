// seamgen kernels: model-agnostic numeric kernels for the transformer engine.
//
// Every function here is pure: it reads the inputs it is given by pointer and
// size and writes only its output. No allocation, except the unpacked gemm()
// (one packing panel of 64*k floats per thread, grown and reused; encoders
// only) and the packed gemm() with Products::kBF16 (X rounded to bf16,
// m*(k+1) values per thread, and for Panels::of_pairs without AVX512-BF16 the
// pairs widened, grown and reused).
// Pointers need no particular
// alignment (PackedMatrix aligns its own storage). Unless a function says
// otherwise, outputs must not overlap
// inputs; "may alias" marks the exceptions.
//
// Two implementations of each kernel:
//  - seamgen::kernels::*       SIMD (Google Highway), dispatched at run time to
//                              the best target the CPU supports;
//  - seamgen::kernels::ref::*  plain scalar C++ in sequential order, compiled
//                              without auto-vectorisation. Tests and
//                              benchmarks compare the two.
// ref has a few functions more than the dispatched side: the references of
// the packed kernels on bf16 weights and of the packed gemm's bf16 products
// (namespace ref below).
//
// Code that runs a whole forward pass per SIMD target should include
// seamgen/kernels/ops-inl.h inside its own foreach_target translation unit
// instead of calling these dispatched entry points once per op.
//
// No Highway type appears in this header.
#ifndef SEAMGEN_KERNELS_KERNELS_H_
#define SEAMGEN_KERNELS_KERNELS_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace seamgen::kernels {

// bfloat16 storage: the upper 16 bits of an IEEE float32. Same layout as
// torch.bfloat16 and hwy::bfloat16_t.
struct bf16 {
  uint16_t bits;
};
static_assert(sizeof(bf16) == 2, "bf16 must be 2 bytes");

inline float bf16_to_f32(bf16 v) {
  const uint32_t u = static_cast<uint32_t>(v.bits) << 16;
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

// Round to nearest, ties to even (as torch's float -> bfloat16); NaN stays NaN.
inline bf16 f32_to_bf16(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  if ((u & 0x7FFFFFFFu) > 0x7F800000u) return bf16{static_cast<uint16_t>((u >> 16) | 0x40u)};
  u += 0x7FFFu + ((u >> 16) & 1u);
  return bf16{static_cast<uint16_t>(u >> 16)};
}

// ---------------------------------------------------------------------------
// The kernels, declared in kernel_list.inc; the same declarations are
// included again in namespace ref (scalar) below.
// ---------------------------------------------------------------------------
#include "seamgen/kernels/kernel_list.inc"  // IWYU pragma: export

// ---------------------------------------------------------------------------
// Pre-packed weights for the hot paths: the packed gemv (decoder steps) and
// gemm (encoder) on a Panels view (below). A Linear weight W [n, k]
// (nn.Linear [out, in]) is repacked once, at model load, into column panels
// of kPackedPanel outputs:
// panel j is a [k, 64] block whose row p holds W[j * 64 + c, p] for c < 64
// (blocks back to back, the last one zero-padded past n).
//  - f32(): that layout in f32, always present (bf16 sources widened
//    exactly); gemm reads it, and gemv for f32 sources.
//  - b16(): bf16 sources only, the same panels kept in bf16 with each
//    32-column half-row interleaved: element 2i is column i, element 2i + 1
//    is column 16 + i (i < 16), so one 32-bit lane holds two columns and
//    widens with a shift and a mask (no shuffles). gemv reads it: half
//    the bytes per decoder step.
//  - pairs(): every source, the same panels in bf16 (f32 sources rounded to
//    nearest even) with k taken two at a time: panel j is a [ceil(k/2), 64]
//    block of 32-bit pairs, pair (q, c) holding W[j * 64 + c, 2q] (low half)
//    and W[j * 64 + c, 2q + 1] (high half; 0 past k), the operand layout of
//    AVX512-BF16 vdpbf16ps. gemm with Products::kBF16 reads it. pack() of a bf16
//    source makes it only where the CPU has AVX512-BF16 (else nullptr);
//    pack_lazy() makes any layout when it is first read.
// The layouts are the same for every SIMD target, so a matrix packed once
// serves whichever target dispatch picks. Storage is 64-byte aligned; the
// object is move-only.
constexpr size_t kPackedPanel = 64;

struct Panels;

class PackedMatrix {
 public:
  PackedMatrix() = default;
  // Packs every layout now (W may be freed afterwards).
  static PackedMatrix pack(const float* W, size_t n, size_t k);
  static PackedMatrix pack(const bf16* W, size_t n, size_t k);
  // Packs each layout the first time it is read (thread-safe), so a process
  // builds only the layouts its CPU and its calls use (the decoder reads
  // b16(), the encoder f32()). W must stay valid and unchanged for the
  // matrix's lifetime (the weights of a loaded model).
  static PackedMatrix pack_lazy(const float* W, size_t n, size_t k);
  static PackedMatrix pack_lazy(const bf16* W, size_t n, size_t k);
  // pack_lazy with layouts made beforehand (f32 panels and pairs, and for a
  // bf16 W the interleaved bf16 panels; any may be nullptr), used in place:
  // they must stay valid for the matrix's lifetime and hold exactly what
  // pack_lazy() makes when read (e.g. packed at build time). An f32 W may
  // be nullptr when both its layouts are given.
  static PackedMatrix from_prepacked(const float* W, size_t n, size_t k, const float* f32,
                                     const bf16* pairs = nullptr);
  static PackedMatrix from_prepacked(const bf16* W, size_t n, size_t k, const float* f32, const bf16* b16,
                                     const bf16* pairs = nullptr);

  PackedMatrix(PackedMatrix&& o) noexcept;
  PackedMatrix& operator=(PackedMatrix&& o) noexcept;
  ~PackedMatrix();

  size_t rows() const { return n_; }  // n: outputs
  size_t cols() const { return k_; }  // k: inputs
  bool is_bf16() const { return src_bf16_; }  // the source was bf16
  const float* f32() const { return static_cast<const float*>(get(kF32)); }
  const bf16* b16() const { return src_bf16_ ? static_cast<const bf16*>(get(kB16)) : nullptr; }
  const bf16* pairs() const { return static_cast<const bf16*>(get(kPairs)); }
  // This matrix as the operand of the packed gemv / gemm (defined below): a
  // view that reads each layout through the getters above, so only the
  // layout a product reads is made.
  Panels panels() const;
  size_t bytes() const;  // the layouts made so far, together
  bool empty() const { return lazy_ == nullptr && layout_[kF32].load() == nullptr; }  // default-made

 private:
  enum Layout { kF32 = 0, kB16 = 1, kPairs = 2 };
  struct Lazy;
  static PackedMatrix lazy(const void* W, size_t n, size_t k, bool src_bf16);
  void borrow(int layout, const void* p);  // p (if any) as layout, not freed here
  const void* get(int layout) const;
  void release();
  void steal(PackedMatrix& o);  // o's layouts and state; o left empty
  size_t n_ = 0, k_ = 0;
  bool src_bf16_ = false;
  mutable std::atomic<void*> layout_[3] = {nullptr, nullptr, nullptr};
  uint8_t borrowed_ = 0;  // bit l: layout l is someone else's (from_prepacked)
  Lazy* lazy_ = nullptr;  // source and once-flags of a lazy matrix
};

// The packed products take W as a Panels view: the layouts above of one W
// [n, k], either a PackedMatrix's (PackedMatrix::panels(): each layout made
// when a product first reads it, as PackedMatrix's own getters) or raw
// panels made per part (of_f32, of_pairs). A view neither owns nor copies;
// what it points to must outlive the calls that read it. Each product reads
// exactly one layout (gemv and gemm say which), so a decoder step packs and
// touches only b16() (f32() for an f32 source) and an encoder GEMM only f32()
// or pairs().
struct Panels {
  size_t n = 0, k = 0;  // W [n, k]: n outputs, k inputs
  // Raw panels (packed == nullptr); nullptr = that layout is absent.
  const float* f32 = nullptr;   // ceil(n / 64) panels of [k, 64] floats
  const bf16* pairs = nullptr;  // pairs_elems(n, k) bf16 (pack_pairs_t)
  // A PackedMatrix's layouts (f32 and pairs above stay nullptr).
  const PackedMatrix* packed = nullptr;

  // f32 panels in the PackedMatrix::f32() layout, for matrices that grow in
  // place or are made per part: e.g. a KV cache of keys written one output
  // column at a time, or activations B [k, n] row-major on the right of
  // X B (W = B^T: panel j is rows of B's columns j * 64 .. j * 64 + 63).
  // Columns past n may hold anything (they are not stored); gemv reads the
  // last panel only as far as the vectors holding columns < n, gemm all of it.
  static Panels of_f32(const float* P, size_t n, size_t k) { return {n, k, P, nullptr, nullptr}; }
  // bf16 pairs in the PackedMatrix::pairs() layout (pack_pairs_t).
  static Panels of_pairs(const bf16* pairs, size_t n, size_t k) { return {n, k, nullptr, pairs, nullptr}; }
};

inline Panels PackedMatrix::panels() const { return {n_, k_, nullptr, nullptr, this}; }

// y = W x (+ bias): y [n], x [k], bias [n] or nullptr. Same result as the
// unpacked gemv() up to float summation order (f32 accumulation). Reads
// b16() of a bf16-source PackedMatrix (half the bytes per decoder step), else
// the f32 panels (a PackedMatrix's f32(), or of_f32). A view of pairs only
// is an error (aborts).
void gemv(const Panels& W, const float* x, const float* bias, float* y);

// m GEMVs on one W: Y [m, n] = X [m, k] W^T (+ bias), row-major, where row
// i equals gemv(W, X + i k, bias, Y + i n) bit for bit (decoder steps of m
// sequences side by side give each the same numbers as alone). A
// bf16-source PackedMatrix's b16() panels are read once for all m rows
// (the weights widened once per k for a group of rows); f32 panels run m
// gemv calls.
void gemv_rows(const Panels& W, const float* X, const float* bias, float* Y, size_t m);

// Products of the packed gemm.
enum class Products {
  kF32,   // f32 X times the f32 panels
  kBF16,  // bf16 X times bf16 weights (see gemm)
};

// Y = X W^T (+ bias): X [m, k], Y [m, n] row-major, bias [n] or nullptr.
//  - Products::kF32: reads the f32 panels (a PackedMatrix's f32(), or
//    of_f32). Same result as the unpacked gemm() up to float rounding (same
//    summation order). No allocation. A view of pairs only is an error
//    (aborts).
//  - Products::kBF16: each X[i, p] is rounded to bf16 (nearest even) and
//    multiplied by the bf16 weight of W; the products (exact in f32) are
//    accumulated in f32, two k at a time (the odd one, then the even one, as
//    vdpbf16ps), one accumulator per output. Uses AVX512-BF16 (vcvtneps2bf16,
//    vdpbf16ps) on the pairs layout where the CPU has it, else the same
//    arithmetic in f32 FMAs on every target: on f32() for a bf16-source
//    PackedMatrix (its f32 panels hold the bf16 weights exactly, at about the
//    f32 GEMM rate), on pairs() for an f32 source, and on the pairs widened
//    into per-thread f32 panels for of_pairs. Equal results except for
//    denormals (the AVX512-BF16 path flushes denormal weights and the
//    denormal result of each step to zero; both flush denormal activations,
//    except the emulation for an f32-source PackedMatrix). Allocates only
//    per-thread scratch (X rounded: m * (k + 1) values; widened pairs) that
//    grows to the largest product seen. Needs the pairs layout (a
//    PackedMatrix, or of_pairs; of_f32 is an error, and aborts).
// The unpacked gemm() (W [n, k] row-major) keeps its own signature.
void gemm(const float* X, const Panels& W, const float* bias, float* Y, size_t m,
          Products p = Products::kF32);

// The pairs() layout for a right-hand side made per part: pack_pairs_t
// writes W = B^T [n, k] for B [k, n] row-major (e.g. activations on the right
// of X B) into pairs_elems(n, k) bf16 at out (rounded to nearest even, zero
// padding), exactly what PackedMatrix::pack(W, n, k).pairs() holds; no
// allocation. Panels::of_pairs(out, n, k) is the view gemm reads.
size_t pairs_elems(size_t n, size_t k);
void pack_pairs_t(const float* B, size_t k, size_t n, bf16* out);

// Which layout gemm with Products::kBF16 reads of a bf16 PackedMatrix now:
// pairs() (vdpbf16ps: the CPU has AVX512-BF16 and the dispatched target is
// AVX3) when true, else f32().
bool bf16_gemm_reads_pairs();

// Builds the RoPE tables for positions 0..max_pos-1 (not a hot path; shared
// by both implementations): with h = d_head / 2 and for i < h,
//   inv_freq[i] = base^(-2 i / d_head),
//   cos_table[p * h + i] = cos(p * inv_freq[i]),
//   sin_table[p * h + i] = sin(p * inv_freq[i]),
// evaluated in double and rounded to float. (PyTorch code that evaluates
// p * inv_freq in float32 differs by up to ~3e-5 at p = 400.) base = 10000.
void rope_table(size_t max_pos, size_t d_head, float* cos_table,
                float* sin_table, double base = 10000.0);

// Name of the Highway target the dispatched kernels use now ("AVX3", ...).
const char* simd_target();

// The scalar references: the same kernels (kernel_list.inc again), and
// three with no dispatched SIMD version, kept as the references that the
// tests and benchmarks of the packed kernels compare against.
namespace ref {
#include "seamgen/kernels/kernel_list.inc"  // IWYU pragma: export

// gemv and gemm with bf16 weights W (widened to f32, f32 accumulation):
// the references of the packed gemv and gemm on a PackedMatrix of a bf16
// source.
void gemv(const bf16* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols);
void gemm(const float* X, const bf16* W, const float* bias, float* Y,
          size_t m, size_t k, size_t n);
// Reference of the packed gemm with Products::kBF16: Y[i, j] = bias[j] + sum_p bf16(X[i, p]) *
// bf16(W[j, p]) in f32, p ascending (W [n, k] as for gemm).
void gemm_bf16_products(const float* X, const float* W, const float* bias, float* Y,
                        size_t m, size_t k, size_t n);
}  // namespace ref

// Test support: enumerate compiled targets and force dispatch to one.
namespace testing {
// Highway target bits compiled into seamgen_kernels that this CPU supports,
// best first.
std::vector<int64_t> supported_targets();
const char* target_name(int64_t target);
// Restricts dispatch to `target` (one of supported_targets()); 0 restores the
// normal choice. Not thread-safe: tests only.
void force_target(int64_t target);
// Whether the packed gemm's Products::kBF16 uses vdpbf16ps now: the CPU has AVX512-BF16, the
// dispatched target is AVX3 and use_bf16_dot(false) was not called.
bool bf16_dot_active();
// false: Products::kBF16 takes the f32-FMA path even where vdpbf16ps exists
// (tests compare the two); true restores the normal choice. Not thread-safe.
void use_bf16_dot(bool on);
// A register-only loop of `iters` rounds of 24 independent vector FMAs of
// the dispatched target (peak f32 multiply-add rate); returns a value that
// depends on every FMA. fma_lanes(): f32 lanes per vector of that target,
// so one call performs iters * 24 * fma_lanes() multiply-adds.
float fma_peak_loop(size_t iters);
size_t fma_lanes();
// The same with vdpbf16ps (24 chains of 16 lanes x 2 products: iters * 768
// multiply-adds) where bf16_dot_active(); otherwise does nothing, returns 0.
float bf16_dot_peak_loop(size_t iters);
}  // namespace testing

}  // namespace seamgen::kernels

#endif  // SEAMGEN_KERNELS_KERNELS_H_
