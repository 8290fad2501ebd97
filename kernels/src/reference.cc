// Scalar references for seamgen/kernels/kernels.h: the textbook loop in
// sequential order, float accumulation, libm for transcendental functions.
// Built with -fno-tree-vectorize -fno-tree-slp-vectorize (kernels/CMakeLists)
// and no -march, so they stay scalar and the benchmark ratios are honest.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "seamgen/kernels/kernels.h"

namespace seamgen::kernels::ref {
namespace {

inline float to_f32(float v) { return v; }
inline float to_f32(bf16 v) { return bf16_to_f32(v); }

template <typename T>
float dot_t(const float* a, const T* b, size_t n) {
  float s = 0.0f;
  for (size_t i = 0; i < n; ++i) s += a[i] * to_f32(b[i]);
  return s;
}

template <typename T>
void gemv_t(const T* W, const float* x, const float* bias, float* y, size_t rows,
            size_t cols) {
  for (size_t r = 0; r < rows; ++r) {
    y[r] = dot_t(x, W + r * cols, cols) + (bias ? bias[r] : 0.0f);
  }
}

template <typename T>
void gemm_t(const float* X, const T* W, const float* bias, float* Y, size_t m,
            size_t k, size_t n) {
  for (size_t i = 0; i < m; ++i) {
    for (size_t j = 0; j < n; ++j) {
      Y[i * n + j] = dot_t(X + i * k, W + j * k, k) + (bias ? bias[j] : 0.0f);
    }
  }
}

template <typename T>
void gather_dot_t(const float* q, const T* K, const uint32_t* ids, float* logits,
                  size_t n_ids, size_t d) {
  for (size_t k = 0; k < n_ids; ++k) logits[k] = dot_t(q, K + size_t{ids[k]} * d, d);
}

}  // namespace

float dot(const float* a, const float* b, size_t n) { return dot_t(a, b, n); }

void gemv(const float* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols) {
  gemv_t(W, x, bias, y, rows, cols);
}
// ref only (no dispatched bf16 gemv): the reference of the packed gemv on bf16
// weights.
void gemv(const bf16* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols) {
  gemv_t(W, x, bias, y, rows, cols);
}

void gemv_trans(const float* A, size_t lda, const float* x, float* y, size_t k,
                size_t n) {
  for (size_t c = 0; c < n; ++c) {
    float s = 0.0f;
    for (size_t p = 0; p < k; ++p) s += x[p] * A[p * lda + c];
    y[c] = s;
  }
}

void gemm(const float* X, const float* W, const float* bias, float* Y, size_t m,
          size_t k, size_t n) {
  gemm_t(X, W, bias, Y, m, k, n);
}
// ref only (no dispatched bf16 gemm): the reference of the packed gemm on bf16
// weights.
void gemm(const float* X, const bf16* W, const float* bias, float* Y, size_t m,
          size_t k, size_t n) {
  gemm_t(X, W, bias, Y, m, k, n);
}

void gemm_bf16_products(const float* X, const float* W, const float* bias, float* Y,
                        size_t m, size_t k, size_t n) {
  for (size_t i = 0; i < m; ++i) {
    for (size_t j = 0; j < n; ++j) {
      float acc = bias ? bias[j] : 0.0f;
      for (size_t p = 0; p < k; ++p) {
        acc += bf16_to_f32(f32_to_bf16(X[i * k + p])) * bf16_to_f32(f32_to_bf16(W[j * k + p]));
      }
      Y[i * n + j] = acc;
    }
  }
}

void softmax(float* x, size_t n) {
  if (n == 0) return;
  float m = -HUGE_VALF;
  for (size_t i = 0; i < n; ++i) m = x[i] > m ? x[i] : m;
  if (!(m > -HUGE_VALF)) {
    std::memset(x, 0, n * sizeof(float));
    return;
  }
  float s = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    x[i] = std::exp(x[i] - m);
    s += x[i];
  }
  const float inv = 1.0f / s;
  for (size_t i = 0; i < n; ++i) x[i] *= inv;
}

void layer_norm(const float* x, const float* gamma, const float* beta, float eps,
                float* out, size_t n) {
  if (n == 0) return;
  float s = 0.0f;
  for (size_t i = 0; i < n; ++i) s += x[i];
  const float mean = s / static_cast<float>(n);
  float q = 0.0f;
  for (size_t i = 0; i < n; ++i) q += (x[i] - mean) * (x[i] - mean);
  const float inv = 1.0f / std::sqrt(q / static_cast<float>(n) + eps);
  for (size_t i = 0; i < n; ++i) out[i] = (x[i] - mean) * inv * gamma[i] + beta[i];
}

void silu(const float* x, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = x[i] / (1.0f + std::exp(-x[i]));
}

void gelu(const float* x, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    out[i] = 0.5f * x[i] * (1.0f + std::erf(x[i] * 0.70710678118654752f));
  }
}

void add(const float* a, const float* b, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = a[i] + b[i];
}

void rope_apply(float* x, size_t n_heads, size_t d_head, const float* cos_table,
                const float* sin_table, size_t pos) {
  const size_t h = d_head / 2;
  const float* c = cos_table + pos * h;
  const float* s = sin_table + pos * h;
  for (size_t head = 0; head < n_heads; ++head) {
    float* v = x + head * d_head;
    for (size_t i = 0; i < h; ++i) {
      const float a = v[i], b = v[i + h];
      v[i] = a * c[i] - b * s[i];
      v[i + h] = b * c[i] + a * s[i];
    }
  }
}

void sincos_features(const float* Bt, size_t dim, size_t n_freq, const float* X, size_t m, float* out,
                     size_t out_stride) {
  for (size_t i = 0; i < m; ++i)
    for (size_t f = 0; f < n_freq; ++f) {
      float t = 0.0f;
      for (size_t c = 0; c < dim; ++c) {
        const float p = X[i * dim + c] * Bt[c * n_freq + f];
        t = t + p;
      }
      out[i * out_stride + f] = std::sin(t);
      out[i * out_stride + n_freq + f] = std::cos(t);
    }
}

void sage_mean(const float* X, const uint32_t* offsets, const uint32_t* indices,
               float* out, size_t n_rows, size_t w) {
  for (size_t i = 0; i < n_rows; ++i) {
    float* o = out + i * w;
    for (size_t c = 0; c < w; ++c) o[c] = 0.0f;
    const uint32_t begin = offsets[i], end = offsets[i + 1];
    for (uint32_t e = begin; e < end; ++e) {
      const float* src = X + size_t{indices[e]} * w;
      for (size_t c = 0; c < w; ++c) o[c] += src[c];
    }
    if (end > begin) {
      const float scale = 1.0f / static_cast<float>(end - begin);
      for (size_t c = 0; c < w; ++c) o[c] *= scale;
    }
  }
}

void gather_dot(const float* q, const float* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d) {
  gather_dot_t(q, K, ids, logits, n_ids, d);
}
void gather_dot(const float* q, const bf16* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d) {
  gather_dot_t(q, K, ids, logits, n_ids, d);
}

}  // namespace seamgen::kernels::ref
