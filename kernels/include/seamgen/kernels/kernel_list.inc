// The kernel declarations of seamgen/kernels/kernels.h, written once for
// both implementations. kernels.h includes this file twice: inside namespace
// seamgen::kernels (the dispatched SIMD kernels) and inside namespace
// seamgen::kernels::ref (the scalar references). It therefore has no include
// guard, on purpose, and must not be included from anywhere else. It uses
// bf16, size_t and uint32_t as kernels.h declares / includes them.

// sum_i a[i] * b[i]. n may be 0 (returns 0).
float dot(const float* a, const float* b, size_t n);

// y[r] = sum_c W[r*cols + c] * x[c] (+ bias[r]); W is [rows, cols]
// row-major (PyTorch nn.Linear weight layout [out, in]). bias may be
// nullptr.
void gemv(const float* W, const float* x, const float* bias, float* y,
          size_t rows, size_t cols);

// y = A^T x: y[c] = sum_{p<k} x[p] * A[p * lda + c] for c < n, with A
// [k, n] row-major at row stride lda >= n (attention: scores from keys
// stored transposed, outputs from value rows). Accumulates down the
// columns, so no horizontal sums; reads A only at c < n.
void gemv_trans(const float* A, size_t lda, const float* x, float* y,
                size_t k, size_t n);

// Y = X W^T (+ bias): X [m, k], W [n, k] (nn.Linear [out, in]),
// bias [n] or nullptr, Y [m, n]; all row-major.
void gemm(const float* X, const float* W, const float* bias, float* Y,
          size_t m, size_t k, size_t n);

// In place x = softmax(x) over n entries, max-subtracted. Entries may be
// -inf (masked); they become exactly 0. If no entry is finite the output
// is all 0 (PyTorch would give NaN).
void softmax(float* x, size_t n);

// out = (x - mean) / sqrt(var + eps) * gamma + beta, biased variance
// (as torch.nn.LayerNorm). out may alias x. n = 0 is a no-op.
void layer_norm(const float* x, const float* gamma, const float* beta,
                float eps, float* out, size_t n);

// out = x * sigmoid(x) (torch.nn.SiLU). out may alias x.
void silu(const float* x, float* out, size_t n);

// EXACT (erf) GELU: out = 0.5 x (1 + erf(x / sqrt 2)), i.e.
// torch.nn.GELU() with the default approximate='none' -- NOT the tanh
// approximation. The SIMD erf is a rational fit (|error| <= 4e-7 in
// erf, evaluated in float32). out may alias x.
void gelu(const float* x, float* out, size_t n);

// out = a + b (residual add). out may alias a or b.
void add(const float* a, const float* b, float* out, size_t n);

// Rotary embedding, rotate-half convention (Hugging Face / LLaMA PyTorch):
// with h = d_head / 2 (d_head even), element i is paired with i + h:
//   out[i]     = x[i]     * cos[p, i] - x[i + h] * sin[p, i]
//   out[i + h] = x[i + h] * cos[p, i] + x[i]     * sin[p, i]   (i < h)
// applied in place to each of n_heads consecutive head vectors of
// d_head floats in x (x is [n_heads, d_head]). cos_table and sin_table
// are [max_pos, d_head / 2] from rope_table(); p = pos < max_pos.
void rope_apply(float* x, size_t n_heads, size_t d_head,
                const float* cos_table, const float* sin_table, size_t pos);

// Sine-cosine features of m rows X [m, dim] (row-major) with Bt [dim,
// n_freq] = B^T (any 2 pi folded into B):
//   t[f] = (((0 + X[i,0] Bt[0,f]) + X[i,1] Bt[1,f]) + ...), products not
//   fused with the sums; out[i * out_stride + f] = sin t[f],
//   out[i * out_stride + n_freq + f] = cos t[f]; out_stride >= 2 n_freq.
// The SIMD sin / cos are Highway's (within a few ULP for |t| < 39000).
void sincos_features(const float* Bt, size_t dim, size_t n_freq,
                     const float* X, size_t m, float* out,
                     size_t out_stride);

// GraphSAGE mean aggregation over a CSR adjacency of n_rows rows:
// out[i, :] = mean over e in [offsets[i], offsets[i+1]) of
//             X[indices[e], :], and 0 where the row has no neighbours.
// X and out are row-major with row width w; offsets has n_rows + 1
// entries.
void sage_mean(const float* X, const uint32_t* offsets,
               const uint32_t* indices, float* out, size_t n_rows,
               size_t w);

// Pointer logits over a candidate set: logits[k] = dot(q, K[ids[k], :])
// for k < n_ids, with K [n_rows, d] row-major and ids[k] < n_rows.
void gather_dot(const float* q, const float* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d);
void gather_dot(const float* q, const bf16* K, const uint32_t* ids,
                float* logits, size_t n_ids, size_t n_rows, size_t d);
