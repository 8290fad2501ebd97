// Session: the per-part encoder, the cached decoder step, the decode mask and
// the sampling loop. Each function mirrors the trainer/model.py code named in
// its comment; kernels come from seamgen/kernels/kernels.h.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "model/model_cues.h"
#include "base/error.h"
#include "seamgen/kernels/kernels.h"
#include "model/folded_weights.h"
#include "model/model.h"
#include "model/rng.h"
#include "model/sampler.h"
#include "seams/seams.h"

namespace seamgen {

namespace k = seamgen::kernels;

namespace {

constexpr uint64_t kDecodeStream = 0xDEC0DE;

const k::bf16* as_bf16(const uint16_t* p) { return reinterpret_cast<const k::bf16*>(p); }

template <typename T>
T* grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

// Y[m, out] = X[m, in] W^T + b on the weight's packed layouts (every Linear
// of a Model is packed at load); bf16: bf16 products for m > 1
// (EncoderMath::kBF16).
void linear(const Linear& L, const float* X, float* Y, size_t m, bool bf16 = false) {
  if (m == 0) return;
  if (m == 1) k::gemv(L.packed->panels(), X, L.b, Y);
  else k::gemm(X, L.packed->panels(), L.b, Y, m, bf16 ? k::Products::kBF16 : k::Products::kF32);
}

void layer_norm_rows(const LayerNormW& ln, float eps, const float* X, float* Y, size_t m, size_t n) {
  for (size_t i = 0; i < m; ++i) k::layer_norm(X + i * n, ln.gamma, ln.beta, eps, Y + i * n, n);
}

// Multi-head attention for many query rows (trainer/model.py attend), as two
// GEMMs per head: for each head h, S = Q_h K_h^T / sqrt(d_head) [m, n_k],
// softmax per row, O_h = S V_h. Heads are contiguous column blocks of width
// d_head in Q, K, V. Scratch `ws` holds the packed head blocks and S.
struct AttnScratch {
  std::vector<float> qh, kh, vt, s, oh;
};
void attention_rows(const float* Q, size_t q_stride, size_t m, const float* K, const float* V, size_t kv_stride,
                    size_t n_k, int n_heads, int d_head, float* out, size_t out_stride, AttnScratch& ws) {
  const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(d_head)));
  const size_t dh = d_head;
  float* qh = grow(ws.qh, m * dh);
  float* kh = grow(ws.kh, n_k * dh);
  float* vt = grow(ws.vt, dh * n_k);
  float* S = grow(ws.s, m * n_k);
  float* oh = grow(ws.oh, m * dh);
  for (int h = 0; h < n_heads; ++h) {
    const size_t c0 = h * dh;
    for (size_t i = 0; i < m; ++i) std::memcpy(qh + i * dh, Q + i * q_stride + c0, dh * sizeof(float));
    for (size_t j = 0; j < n_k; ++j) {
      std::memcpy(kh + j * dh, K + j * kv_stride + c0, dh * sizeof(float));
      for (size_t c = 0; c < dh; ++c) vt[c * n_k + j] = V[j * kv_stride + c0 + c];
    }
    k::gemm(qh, kh, nullptr, S, m, dh, n_k);
    for (size_t i = 0; i < m; ++i) {
      float* row = S + i * n_k;
      for (size_t j = 0; j < n_k; ++j) row[j] *= scale;
      k::softmax(row, n_k);
    }
    k::gemm(S, vt, nullptr, oh, m, n_k, dh);
    for (size_t i = 0; i < m; ++i) std::memcpy(out + i * out_stride + c0, oh + i * dh, dh * sizeof(float));
  }
}

// Softmax-weighted sum of the value rows V [n, d_head] into out; scores
// are already scaled by 1/sqrt(d_head) (the query was).
void attend_values(const float* V, size_t n, int d_head, float* scores, float* out) {
  k::softmax(scores, n);
  k::gemv_trans(V, d_head, scores, out, n, d_head);
}

// One query, one head, over n keys: keys stored transposed (Kt [d_head, n]
// at row stride kt_stride >= n), values as rows (V [n, d_head]); both
// products accumulate down columns (gemv_trans), no horizontal sums.
// q is pre-scaled by 1/sqrt(d_head). scores: n floats.
void attend_head(const float* q, const float* Kt, size_t kt_stride, const float* V, size_t n, int d_head,
                 float* scores, float* out) {
  k::gemv_trans(Kt, kt_stride, q, scores, d_head, n);
  attend_values(V, n, d_head, scores, out);
}

// Self-attention key cache of one head in key panels: position t's key goes
// to column t % 64 of panel t / 64, a [d_head, 64] block (the PackedMatrix
// f32 layout), so the scores of positions 0..n-1 are one gemv of
// Panels::of_f32 over a contiguous stream.
constexpr size_t kKeyPanel = k::kPackedPanel;
size_t key_panels_floats(size_t t_cap, size_t d_head) {
  return (t_cap + kKeyPanel - 1) / kKeyPanel * kKeyPanel * d_head;
}

// Floats of the f32 column panels (the PackedMatrix f32 layout) of a
// right-hand side W [n, k]: ceil(n / 64) panels of [k, 64].
size_t panels_floats(size_t n, size_t k) { return (n + kKeyPanel - 1) / kKeyPanel * k * kKeyPanel; }

// Element (r, c) of a Linear weight [out, in], f32 or bf16.
float weight_at(const Linear& L, size_t r, size_t c) {
  const size_t i = r * static_cast<size_t>(L.in) + c;
  return L.w16 ? k::bf16_to_f32(k::bf16{L.w16[i]}) : L.w32[i];
}

// The shape -> vertex cross-attention has only M = n_latents keys, fixed per
// part, so its query and output projections fold into them: per head h,
//   scores_h = LN_q(x) (s K_h Wq_h)^T + s K_h bq_h       (s = 1/sqrt(d_head))
//   out      = sum_h softmax(scores_h) (V_h Wout_h^T) + bout,
// two GEMMs of H*M columns per vertex instead of d-wide Q and output
// projections plus the per-head products. Worth it while H*M <= d.
bool fold_vx_attention(const ModelConfig& c) {
  return static_cast<size_t>(c.n_heads) * c.n_latents <= static_cast<size_t>(c.d);
}

// The shape stream's first cross block has the reverse shape: its M queries
// are the learned latents, the same for every part, and its Np keys are the
// part's surface points. Its query projection folds into the key weights
// once per Session: per head h and latent j,
//   a_hj = s Wk_h^T q_hj,  c_hj = s q_hj . bk_h   (q = LN_q(latents) Wq^T + bq)
//   scores_hj[i] = LN_kv(x_i) . a_hj + c_hj
//   out_hj = (sum_i softmax(scores_hj)_i LN_kv(x_i)) Wv_h^T + bv_h
// (the weights sum to 1, so the value bias comes out of the sum): two GEMMs
// of H*M rows over the Np normalised points and an [M, d] x [d, d_head]
// product per head, instead of the [Np, 2d] key/value projection and the
// per-head attention products. Same predicate as fold_vx_attention.
bool fold_point_attention(const ModelConfig& c) { return fold_vx_attention(c); }

// [sin(x B^T), cos(x B^T), x] for m rows of x [m, 6], with Bt = B^T [6, F]
// (B [F, 6], 2 pi folded in). Output rows at stride out_stride >= 2 F + 6
// (0: 2 F + 6).
void fourier6(const float* Bt, int F, const float* X, float* out, size_t m, size_t out_stride = 0) {
  const size_t w = out_stride ? out_stride : 2 * F + 6;
  k::sincos_features(Bt, 6, static_cast<size_t>(F), X, m, out, w);
  for (size_t i = 0; i < m; ++i) std::memcpy(out + i * w + 2 * F, X + i * 6, 6 * sizeof(float));
}

// B [F, 6] as B^T [6, F] (sincos_features' layout).
std::vector<float> transpose_f6(const float* B, int F) {
  std::vector<float> t(6 * static_cast<size_t>(F));
  for (int f = 0; f < F; ++f)
    for (int c = 0; c < 6; ++c) t[static_cast<size_t>(c) * F + f] = B[f * 6 + c];
  return t;
}

}  // namespace

namespace {

// What fold_weights and fold_weights_prebuilt both compute (transposes).
void fold_transposes(const Model& model, FoldedWeights& f) {
  const ModelConfig& c = model.config();
  const ModelWeights& w = model.weights();
  f.vert_bt = transpose_f6(w.vert_fourier_B, c.fourier_v);
  f.point_bt = transpose_f6(w.point_fourier_B, c.fourier_p);
  if (c.cues) {
    const int hidden = c.cue_hidden, dim = c.cue_dim;
    f.cue_w2t.resize(static_cast<size_t>(hidden) * dim);
    for (int o = 0; o < dim; ++o)
      for (int i = 0; i < hidden; ++i)
        f.cue_w2t[static_cast<size_t>(i) * dim + o] = weight_at(w.cue_mlp2, o, i);
    f.cue_w1t.resize(static_cast<size_t>(kCueFeatures) * hidden);
    for (int o = 0; o < hidden; ++o)
      for (int i = 0; i < kCueFeatures; ++i)
        f.cue_w1t[static_cast<size_t>(i) * hidden + o] = weight_at(w.cue_mlp1, o, i);
  }
}

// Wv_h, rows d + h d_head .. of kv [2d, d] (the model's: lives as long).
k::PackedMatrix value_rows(const Linear& kv, size_t d, size_t dh, size_t h, const float* f32 = nullptr,
                           const k::bf16* pairs = nullptr) {
  const size_t r0 = d + h * dh;
  return kv.w16 ? k::PackedMatrix::from_prepacked(as_bf16(kv.w16 + r0 * d), dh, d, f32, nullptr, pairs)
                : k::PackedMatrix::from_prepacked(kv.w32 + r0 * d, dh, d, f32, pairs);
}

}  // namespace

std::unique_ptr<FoldedWeights> fold_weights(const Model& model) {
  auto f = std::make_unique<FoldedWeights>();
  const ModelConfig& c = model.config();
  const ModelWeights& w = model.weights();
  const size_t d = c.d;
  fold_transposes(model, *f);
  if (fold_vx_attention(c)) {
    const size_t dh = c.d_head, H = c.n_heads, L = w.vx.size();
    f->vx_wqt.resize(L * H * d * dh);
    f->vx_wo.resize(L * H * d * dh);
    for (size_t l = 0; l < L; ++l)
      for (size_t h = 0; h < H; ++h) {
        float* qt = f->vx_wqt.data() + (l * H + h) * d * dh;
        float* wo = f->vx_wo.data() + (l * H + h) * d * dh;
        for (size_t i = 0; i < d; ++i)
          for (size_t cc = 0; cc < dh; ++cc) {
            qt[i * dh + cc] = weight_at(w.vx[l].q, h * dh + cc, i);
            wo[i * dh + cc] = weight_at(w.vx[l].out, i, h * dh + cc);
          }
        // Packed when a product first reads them: the encoder's math reads
        // one layout of the two.
        f->vx_wqt_p.push_back(k::PackedMatrix::pack_lazy(qt, d, dh));
        f->vx_wo_p.push_back(k::PackedMatrix::pack_lazy(wo, d, dh));
      }
  }
  if (fold_point_attention(c)) {
    const size_t dh = c.d_head, H = c.n_heads, M = c.n_latents, HM = H * M;
    const AttnBlockW& W = w.pt_cross;
    std::vector<float> ln(M * d), q(M * d);
    layer_norm_rows(W.ln_q, c.ln_eps, w.latents, ln.data(), M, d);
    linear(W.q, ln.data(), q.data(), M);
    const double scale = 1.0 / std::sqrt(static_cast<double>(dh));
    std::vector<float>& pt_a = f->pt_a;
    pt_a.assign(HM * d, 0.0f);
    f->pt_ab.assign(HM, 0.0f);
    std::vector<double> acc(d);
    for (size_t h = 0; h < H; ++h)
      for (size_t j = 0; j < M; ++j) {
        std::fill(acc.begin(), acc.end(), 0.0);
        double cb = 0.0;
        for (size_t cc = 0; cc < dh; ++cc) {
          const double qv = q[j * d + h * dh + cc];
          const size_t r = h * dh + cc;  // key row r of kv [2d, d]
          for (size_t i = 0; i < d; ++i) acc[i] += qv * weight_at(W.kv, r, i);
          if (W.kv.b) cb += qv * W.kv.b[r];
        }
        float* row = pt_a.data() + (h * M + j) * d;
        for (size_t i = 0; i < d; ++i) row[i] = static_cast<float>(scale * acc[i]);
        f->pt_ab[h * M + j] = static_cast<float>(scale * cb);
      }
    f->pt_a_p = k::PackedMatrix::pack_lazy(pt_a.data(), HM, d);
    for (size_t h = 0; h < H; ++h) f->pt_wv_p.push_back(value_rows(W.kv, d, dh, h));
  }
  return f;
}

namespace {

std::string fold_name(const char* what, size_t i) { return std::string("fold.") + what + "." + std::to_string(i); }

}  // namespace

std::vector<weights::PrepackedEntry> prefolded_entries(const FoldedWeights& f) {
  std::vector<weights::PrepackedEntry> out;
  auto add = [&](const std::string& name, const k::PackedMatrix& P) {
    const size_t n = P.rows(), kk = P.cols();
    const char* a = reinterpret_cast<const char*>(P.f32());
    out.push_back({name, 0, n, kk, std::vector<char>(a, a + panels_floats(n, kk) * sizeof(float))});
    const char* q = reinterpret_cast<const char*>(P.pairs());
    out.push_back({name, 2, n, kk, std::vector<char>(q, q + k::pairs_elems(n, kk) * 2)});
  };
  for (size_t i = 0; i < f.vx_wqt_p.size(); ++i) add(fold_name("vx_wqt", i), f.vx_wqt_p[i]);
  for (size_t i = 0; i < f.vx_wo_p.size(); ++i) add(fold_name("vx_wo", i), f.vx_wo_p[i]);
  if (!f.pt_a_p.empty()) {
    add("fold.pt_a", f.pt_a_p);
    const k::PackedMatrix b = k::PackedMatrix::pack_lazy(f.pt_ab.data(), f.pt_ab.size(), 1);
    const char* a = reinterpret_cast<const char*>(b.f32());
    out.push_back({"fold.pt_ab", 0, f.pt_ab.size(), 1, std::vector<char>(a, a + panels_floats(f.pt_ab.size(), 1) * sizeof(float))});
  }
  for (size_t h = 0; h < f.pt_wv_p.size(); ++h) add(fold_name("pt_wv", h), f.pt_wv_p[h]);
  return out;
}

std::unique_ptr<FoldedWeights> fold_weights_prebuilt(const Model& model, std::span<const uint8_t> bytes) {
  std::map<std::pair<std::string_view, uint32_t>, weights::PrepackedView> views;
  for (const weights::PrepackedView& v : weights::parse_prepacked(bytes.data(), bytes.size(), model.file_checksum()))
    views[{v.name, v.layout}] = v;
  if (views.empty()) return nullptr;
  const ModelConfig& c = model.config();
  const ModelWeights& w = model.weights();
  const size_t d = c.d, dh = c.d_head, H = c.n_heads;
  // Both layouts of entry `name`, shaped [n, kk]; false when one is missing.
  auto layouts = [&](const std::string& name, size_t n, size_t kk, const float*& f32, const k::bf16*& pairs) {
    const auto a = views.find({name, 0}), b = views.find({name, 2});
    if (a == views.end() || b == views.end() || a->second.n != n || a->second.k != kk || b->second.n != n ||
        b->second.k != kk)
      return false;
    f32 = static_cast<const float*>(a->second.data);
    pairs = static_cast<const k::bf16*>(b->second.data);
    return true;
  };
  auto f = std::make_unique<FoldedWeights>();
  fold_transposes(model, *f);
  const float* f32 = nullptr;
  const k::bf16* pairs = nullptr;
  if (fold_vx_attention(c))
    for (size_t i = 0; i < w.vx.size() * H; ++i) {
      if (!layouts(fold_name("vx_wqt", i), d, dh, f32, pairs)) return nullptr;
      f->vx_wqt_p.push_back(k::PackedMatrix::from_prepacked(static_cast<const float*>(nullptr), d, dh, f32, pairs));
      if (!layouts(fold_name("vx_wo", i), d, dh, f32, pairs)) return nullptr;
      f->vx_wo_p.push_back(k::PackedMatrix::from_prepacked(static_cast<const float*>(nullptr), d, dh, f32, pairs));
    }
  if (fold_point_attention(c)) {
    const size_t HM = H * c.n_latents;
    if (!layouts("fold.pt_a", HM, d, f32, pairs)) return nullptr;
    f->pt_a_p = k::PackedMatrix::from_prepacked(static_cast<const float*>(nullptr), HM, d, f32, pairs);
    const auto b = views.find({"fold.pt_ab", 0});
    if (b == views.end() || b->second.n != HM || b->second.k != 1) return nullptr;
    const float* ab = static_cast<const float*>(b->second.data);  // [HM, 1] panels: the vector, padded
    f->pt_ab.assign(ab, ab + HM);
    for (size_t h = 0; h < H; ++h) {
      if (!layouts(fold_name("pt_wv", h), dh, d, f32, pairs)) return nullptr;
      f->pt_wv_p.push_back(value_rows(w.pt_cross.kv, d, dh, h, f32, pairs));
    }
  }
  return f;
}

// Every buffer of a Session. Vectors grow in encode() to the largest part seen
// and are never resized in a decode step.
struct Session::Buffers {
  // per part (rows = vertices, points or latents)
  std::vector<float> vx, feat, p, sage_a, sage_b, agg, y2, cat, h;
  std::vector<float> rn, rq, ratt, rtmp, rhid, memn, memkv;  // block scratch, rows_max rows
  std::vector<float> X, lat, Z, Zn;
  std::vector<float> cand, keys;
  AttnScratch ws;
  // folded vx attention (fold_vx_attention): per vx layer and head, Wq_h^T
  // and Wout[:, h] as [d, d_head], packed (built with the Session); per part,
  // the folded score matrix [H*M, d] and bias [H*M], the folded output matrix
  // [d, H*M], and the scores of every vertex [N, H*M]
  // per part: A^T and U^T as f32 column panels (Panels::of_f32 right-hand sides)
  std::vector<float> vx_kh, vx_a, vx_ab, vx_ut, vx_s, vx_at_p, vx_ut_p;
  // EncoderMath::kBF16: A^T [d, H*M] row-major, and A^T, U^T as bf16 pairs
  std::vector<float> vx_at;
  std::vector<k::bf16> vx_at_q, vx_ut_q;
  // folded point cross-attention (fold_point_attention): the folded score
  // matrix [H*M, d] and bias [H*M] (built with the Session); per part, the
  // normalised points as column panels [ceil(d / 64), Np, 64], the scores
  // [H*M, Np] and the weighted point sums [H*M, d]
  // [Np, H*M] (scores transposed, as the packed gemm gives them); pt_a packed
  // and the value rows Wv_h [d_head, d] of kv packed per head
  std::vector<float> pt_memp, pt_s, pt_st, pt_pv;
  std::vector<k::bf16> pt_memq;  // memn as bf16 pairs (EncoderMath::kBF16)
  // per decoder layer and head: cross-attention keys transposed [d_head, M]
  // and values [M, d_head] of the shape tokens
  std::vector<float> cross_kt, cross_v;
  std::vector<float> scores;
  std::vector<uint32_t> offsets, indices;
  std::vector<float> logits;      // N + 2
  std::vector<float> cue_bonus;   // N + 2 (cue models)
  // per step
  std::vector<float> x, xn, qkv, att, tmp, hid, q, qout;  // lanes rows each
  // The KV caches, left uninitialised (no memset, and the pages of
  // positions a part never reaches are never touched): a value slot is
  // written before it is read, and a key panel is zeroed when its first
  // position is written (gemv reads a panel's unused columns, never stores them).
  std::unique_ptr<float[]> ktcache;  // [lanes, L, H] key panels of key_panels_floats(t_cap, d_head) (Panels::of_f32)
  std::unique_ptr<float[]> vcache;   // [lanes, L, H, t_cap, d_head]
  std::vector<float> rope_cos, rope_sin;  // [t_cap, d_head / 2]
};

Session::Session(const Model& model, int t_max, int lanes)
    : model_(model), cfg_(model.config()), t_cap_(t_max > 0 ? t_max : model.config().t_max),
      lanes_(lanes), fw_(&model.folded()), b_(std::make_unique<Buffers>()) {
  if (lanes < 1) throw Error(ErrorCode::kInvalidArgument, "Session: lanes must be >= 1");
  const ModelConfig& c = cfg_;
  const size_t d = c.d, R = static_cast<size_t>(lanes);
  b_->x.resize(R * d);
  b_->xn.resize(R * d);
  b_->qkv.resize(R * 3 * d);
  b_->att.resize(R * d);
  b_->tmp.resize(R * d);
  b_->hid.resize(R * static_cast<size_t>(c.ffn_mult) * d);
  b_->q.resize(R * d);
  b_->qout.resize(R * d);
  b_->ktcache.reset(new float[R * c.n_dec_layers * c.n_heads * key_panels_floats(t_cap_, c.d_head)]);
  b_->vcache.reset(new float[R * c.n_dec_layers * t_cap_ * d]);
  b_->rope_cos.resize(static_cast<size_t>(t_cap_) * (c.d_head / 2));
  b_->rope_sin.resize(static_cast<size_t>(t_cap_) * (c.d_head / 2));
  k::rope_table(t_cap_, c.d_head, b_->rope_cos.data(), b_->rope_sin.data(), c.rope_base);
  if (c.cues || c.vert_cues) cues_ = std::make_unique<Cues>(model);
  b_->cross_kt.resize(static_cast<size_t>(c.n_dec_layers) * c.n_latents * d);
  b_->cross_v.resize(static_cast<size_t>(c.n_dec_layers) * c.n_latents * d);
  if (fold_vx_attention(c)) {
    const size_t dh = c.d_head, H = c.n_heads;
    const size_t HM = H * c.n_latents;
    b_->vx_kh.resize(c.n_latents * dh);
    b_->vx_a.resize(HM * d);
    b_->vx_ab.resize(HM);
    b_->vx_ut.resize(d * HM);  // [M, d] (f32), [H*M, d] (bf16)
    if (model.encoder_math() == EncoderMath::kBF16) {
      b_->vx_at.resize(d * HM);
      b_->vx_at_q.resize(k::pairs_elems(HM, d));
      b_->vx_ut_q.resize(k::pairs_elems(d, HM));
    } else {
      b_->vx_at_p.resize(panels_floats(HM, d));
      b_->vx_ut_p.resize(panels_floats(d, HM));
    }
  }
  b_->scores.resize(std::max<size_t>({static_cast<size_t>(t_cap_), static_cast<size_t>(c.n_latents),
                                      static_cast<size_t>(c.n_points)}));
}

Session::~Session() = default;

std::span<const float> Session::candidates() const {
  return {b_->cand.data(), static_cast<size_t>(n_ + 2) * cfg_.d};
}
std::span<const float> Session::keys() const { return {b_->keys.data(), static_cast<size_t>(n_ + 2) * cfg_.d}; }
std::span<const float> Session::shape_tokens() const {
  return {b_->Z.data(), static_cast<size_t>(cfg_.n_latents) * cfg_.d};
}

// ---------------------------------------------------------------------------
// Encoder (SeamModel.encode)

void Session::encode(const PartInput& in) {
  const ModelConfig& c = cfg_;
  Buffers& B = *b_;
  const int N = in.n_vertices;
  if (N <= 0) throw Error(ErrorCode::kInvalidArgument, "encode: a part needs at least one vertex");
  if (in.n_points != c.n_points)
    throw Error(ErrorCode::kInvalidArgument, "encode: " + std::to_string(in.n_points) +
                                                 " surface points given, the model takes " +
                                                 std::to_string(c.n_points));
  const int E = in.ring_offsets[N];
  if (in.ring_offsets[0] != 0 || E < 0)
    throw Error(ErrorCode::kInvalidArgument, "encode: malformed 1-ring offsets");
  for (int v = 0; v < N; ++v)
    if (in.ring_offsets[v + 1] < in.ring_offsets[v])
      throw Error(ErrorCode::kInvalidArgument, "encode: 1-ring offsets decrease at vertex " + std::to_string(v));
  for (int e = 0; e < E; ++e)
    if (in.ring[e] < 0 || in.ring[e] >= N)
      throw Error(ErrorCode::kInvalidArgument, "encode: 1-ring index out of range");
  if (cues_) {
    if (in.faces == nullptr || in.n_faces <= 0)
      throw Error(ErrorCode::kInvalidArgument,
                  std::string("encode: this model has ") +
                      (c.cues ? "the pointer cue bonus (pointer.cues = 1)" : "vertex crease features (vertex.cues = 1)") +
                      " and needs the part's faces (PartInput::faces, n_faces)");
    for (int i = 0; i < 3 * in.n_faces; ++i)
      if (in.faces[i] < 0 || in.faces[i] >= N)
        throw Error(ErrorCode::kInvalidArgument, "encode: face vertex index out of range");
  }
  n_ = N;
  const size_t d = c.d, Np = c.n_points, M = c.n_latents, Nz = N;
  // The row buffers hold vertex or latent rows (the points have their own:
  // X, memn, memkv, pt_*): sized to the part, a small part touches few pages.
  const size_t rows = std::max(Nz, M);
  grow(B.rn, rows * d);
  grow(B.rq, rows * d);
  grow(B.ratt, rows * d);
  grow(B.rtmp, rows * d);
  grow(B.rhid, rows * c.ffn_mult * d);
  grow(B.memn, std::max(Np, M) * d);
  // cross K|V of the points (unless folded) or of the latents, self Q|K|V
  grow(B.memkv, fold_point_attention(c) ? M * 3 * d : std::max(Np * 2 * d, M * 3 * d));

  // CSR as the kernels and the decode mask take it.
  B.offsets.resize(N + 1);
  B.indices.resize(E);
  for (int v = 0; v <= N; ++v) B.offsets[v] = in.ring_offsets[v];
  for (int e = 0; e < E; ++e) B.indices[e] = in.ring[e];
  mask_.bind(N, B.offsets.data(), B.indices.data());
  if (cues_) cues_->build(N, B.offsets.data(), B.indices.data(), in.positions, in.faces, in.n_faces);
  B.logits.resize(N + 2);
  if (c.cues) B.cue_bonus.resize(N + 2);

  encode_vertices(in);
  encode_shape(in);
  fuse_shape_into_vertices();
  pointer_keys();
  prepare_decoder();
  mask_reset();
}

void Session::enc_linear(const Linear& L, const float* X, float* Y, size_t m) const {
  linear(L, X, Y, m, model_.encoder_math() == EncoderMath::kBF16);
}

// x <- x + CrossAttn(LN_q(x), LN_kv(mem)); x <- x + FFN(LN(x))   (CrossBlock)
void Session::cross_block(const AttnBlockW& W, float* x, size_t m, const float* mem, size_t n_mem) {
  const ModelConfig& c = cfg_;
  Buffers& B = *b_;
  const size_t d = c.d;
  layer_norm_rows(W.ln_kv, c.ln_eps, mem, B.memn.data(), n_mem, d);
  enc_linear(W.kv, B.memn.data(), B.memkv.data(), n_mem);
  layer_norm_rows(W.ln_q, c.ln_eps, x, B.rn.data(), m, d);
  enc_linear(W.q, B.rn.data(), B.rq.data(), m);
  attention_rows(B.rq.data(), d, m, B.memkv.data(), B.memkv.data() + d, 2 * d, n_mem, c.n_heads, c.d_head,
                 B.ratt.data(), d, B.ws);
  enc_linear(W.out, B.ratt.data(), B.rtmp.data(), m);
  k::add(x, B.rtmp.data(), x, m * d);
}

void Session::ffn_block(const AttnBlockW& W, float* x, size_t m) {
  const ModelConfig& c = cfg_;
  Buffers& B = *b_;
  const size_t d = c.d;
  layer_norm_rows(W.ln_ffn, c.ln_eps, x, B.rn.data(), m, d);
  enc_linear(W.fc1, B.rn.data(), B.rhid.data(), m);
  k::gelu(B.rhid.data(), B.rhid.data(), m * c.ffn_mult * d);
  enc_linear(W.fc2, B.rhid.data(), B.rtmp.data(), m);
  k::add(x, B.rtmp.data(), x, m * d);
}

// SeamModel.encode_vertices: Fourier -> MLP -> GraphSAGE -> fuse, into h [N, d].
void Session::encode_vertices(const PartInput& in) {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const int N = n_;
  const size_t d = c.d, Np = c.n_points;
  size_t wmax = c.d_p;
  for (int wl : c.sage_widths) wmax = std::max<size_t>(wmax, wl);
  const size_t w_last = c.sage_widths.empty() ? c.d_p : c.sage_widths.back();
  // vertex features: Fourier (2 F_v + 6), then the crease features (vertex.cues)
  const size_t fvw = 2 * c.fourier_v + 6 + (c.vert_cues ? kVertexCueFeatures : 0), fpw = 2 * c.fourier_p + 6;
  float* vx = grow(B.vx, N * 6);
  for (int v = 0; v < N; ++v) {
    std::memcpy(vx + v * 6, in.positions + v * 3, 3 * sizeof(float));
    std::memcpy(vx + v * 6 + 3, in.normals + v * 3, 3 * sizeof(float));
  }
  float* feat = grow(B.feat, std::max<size_t>(N * fvw, Np * fpw));
  fourier6(fw_->vert_bt.data(), c.fourier_v, vx, feat, N, fvw);
  if (c.vert_cues)
    for (int v = 0; v < N; ++v) cues_->vertex_features(v, feat + v * fvw + 2 * c.fourier_v + 6);
  trace("vert_fourier", feat, N, fvw);
  float* hid = B.rhid.data();
  enc_linear(w.vert_mlp1, feat, hid, N);
  k::gelu(hid, hid, N * c.d_p);
  float* p = grow(B.p, N * c.d_p);
  enc_linear(w.vert_mlp2, hid, p, N);
  trace("p", p, N, c.d_p);
  const float* hcur = p;
  size_t wcur = c.d_p;
  float* sa = grow(B.sage_a, N * wmax);
  float* sb = grow(B.sage_b, N * wmax);
  float* agg = grow(B.agg, N * wmax);
  float* y2 = grow(B.y2, N * wmax);
  for (size_t l = 0; l < w.sage.size(); ++l) {
    const SageLayerW& S = w.sage[l];
    float* out = (l % 2 == 0) ? sa : sb;
    const size_t wo = S.w_self.out;
    k::sage_mean(hcur, B.offsets.data(), B.indices.data(), agg, N, wcur);
    enc_linear(S.w_self, hcur, out, N);
    enc_linear(S.w_neigh, agg, y2, N);
    k::add(out, y2, out, N * wo);
    k::silu(out, out, N * wo);
    layer_norm_rows(S.ln, c.ln_eps, out, out, N, wo);
    trace("sage." + std::to_string(l), out, N, wo);
    hcur = out;
    wcur = wo;
  }
  float* cat = grow(B.cat, N * (w_last + c.d_p));
  for (int v = 0; v < N; ++v) {
    std::memcpy(cat + v * (w_last + c.d_p), hcur + v * w_last, w_last * sizeof(float));
    std::memcpy(cat + v * (w_last + c.d_p) + w_last, p + v * c.d_p, c.d_p * sizeof(float));
  }
  float* h = grow(B.h, N * d);
  enc_linear(w.fuse, cat, h, N);
  trace("h_fused", h, N, d);

}

// SeamModel.encode_shape: points -> Fourier -> Linear -> Perceiver, into the
// shape tokens Z [M, d].
void Session::encode_shape(const PartInput& in) {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, Np = c.n_points, M = c.n_latents;
  float* feat = B.feat.data();  // sized by encode_vertices for the points too
  fourier6(fw_->point_bt.data(), c.fourier_p, in.points, feat, Np);
  float* X = grow(B.X, Np * d);
  enc_linear(w.point_in, feat, X, Np);
  trace("point_tokens", X, Np, d);
  float* lat = grow(B.lat, M * d);
  std::memcpy(lat, w.latents, M * d * sizeof(float));

  if (fold_point_attention(c)) folded_point_block(lat);
  else cross_block(w.pt_cross, lat, M, X, Np);
  ffn_block(w.pt_cross, lat, M);
  for (const AttnBlockW& S : w.pt_self) {  // SelfBlock: no mask, no RoPE
    layer_norm_rows(S.ln_q, c.ln_eps, lat, B.rn.data(), M, d);
    enc_linear(S.qkv, B.rn.data(), B.memkv.data(), M);  // [M, 3d]
    attention_rows(B.memkv.data(), 3 * d, M, B.memkv.data() + d, B.memkv.data() + 2 * d, 3 * d, M, c.n_heads,
                   c.d_head, B.ratt.data(), d, B.ws);
    enc_linear(S.out, B.ratt.data(), B.rtmp.data(), M);
    k::add(lat, B.rtmp.data(), lat, M * d);
    ffn_block(S, lat, M);
  }
  float* Z = grow(B.Z, M * d);
  layer_norm_rows(w.pt_ln_out, c.ln_eps, lat, Z, M, d);
  trace("Z", Z, M, d);

}

// The folded point cross block (fold_point_attention) on the latents x [M, d].
void Session::folded_point_block(float* x) {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, Np = c.n_points, M = c.n_latents;
  const bool bf16 = model_.encoder_math() == EncoderMath::kBF16;
  const k::Products prod = bf16 ? k::Products::kBF16 : k::Products::kF32;
  const float* X = B.X.data();
  const AttnBlockW& W = w.pt_cross;
  const size_t H = c.n_heads, dh = c.d_head, HM = H * M;
  float* memn = B.memn.data();
  layer_norm_rows(W.ln_kv, c.ln_eps, X, memn, Np, d);
  // memn as the right-hand side of pv = softmax(S) memn: its column panels
  // (the PackedMatrix f32 layout of memn^T), one row piece at a time, or
  // their bf16 pairs (EncoderMath::kBF16)
  const size_t panels = (d + kKeyPanel - 1) / kKeyPanel;
  float* memp = nullptr;
  k::bf16* memq = nullptr;
  if (bf16) {
    memq = grow(B.pt_memq, k::pairs_elems(d, Np));
    k::pack_pairs_t(memn, Np, d, memq);
  } else {
    memp = grow(B.pt_memp, panels * Np * kKeyPanel);
    for (size_t j = 0; j < panels; ++j) {
      const size_t c0 = j * kKeyPanel, w = std::min(kKeyPanel, d - c0);
      for (size_t i = 0; i < Np; ++i)
        std::memcpy(memp + (j * Np + i) * kKeyPanel, memn + i * d + c0, w * sizeof(float));
    }
  }
  // S^T = memn pt_a^T [Np, H*M] (each score the same p-ascending sum as
  // S = pt_a memn^T), then S row by row with the bias, softmax per row
  float* St = grow(B.pt_st, Np * HM);
  k::gemm(memn, fw_->pt_a_p.panels(), nullptr, St, Np, prod);
  float* S = grow(B.pt_s, HM * Np);
  for (size_t r = 0; r < HM; ++r) {
    float* row = S + r * Np;
    const float cb = fw_->pt_ab[r];
    for (size_t i = 0; i < Np; ++i) row[i] = St[i * HM + r] + cb;
    k::softmax(row, Np);
  }
  float* pv = grow(B.pt_pv, HM * d);
  if (bf16) k::gemm(S, k::Panels::of_pairs(memq, d, Np), nullptr, pv, HM, k::Products::kBF16);
  else k::gemm(S, k::Panels::of_f32(memp, d, Np), nullptr, pv, HM);
  // out_h = Pv_h Wv_h^T + bv_h: Wv_h is rows d + h d_head .. of kv [2d, d]
  float* oh = B.rq.data();
  for (size_t hd = 0; hd < H; ++hd) {
    const size_t r0 = d + hd * dh;
    const float* bv = W.kv.b ? W.kv.b + r0 : nullptr;
    k::gemm(pv + hd * M * d, fw_->pt_wv_p[hd].panels(), bv, oh, M, prod);
    for (size_t j = 0; j < M; ++j) std::memcpy(B.ratt.data() + j * d + hd * dh, oh + j * dh, dh * sizeof(float));
  }
  enc_linear(W.out, B.ratt.data(), B.rtmp.data(), M);
  k::add(x, B.rtmp.data(), x, M * d);
}

// SeamModel.encode, after the two streams: the shape -> vertex cross blocks
// on h, then LN, into the candidates cand [N + 2, d] ([EOC], [EOS], vertices).
void Session::fuse_shape_into_vertices() {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, M = c.n_latents;
  const int N = n_;
  float* h = B.h.data();
  const float* Z = B.Z.data();
  const bool fold = fold_vx_attention(c);
  if (fold) grow(B.vx_s, static_cast<size_t>(N) * c.n_heads * M);  // every vertex's scores (folded_cross_block)
  for (size_t l = 0; l < w.vx.size(); ++l) {
    if (fold) folded_cross_block(l, h, N);
    else cross_block(w.vx[l], h, N, Z, M);
    ffn_block(w.vx[l], h, N);
    trace("vx." + std::to_string(l), h, N, d);
  }
  float* cand = grow(B.cand, (N + 2) * d);
  std::memcpy(cand, w.special, 2 * d * sizeof(float));
  layer_norm_rows(w.vert_ln_out, c.ln_eps, h, cand + 2 * d, N, d);
  trace("cand", cand, N + 2, d);
}

// The folded cross block (fold_vx_attention) of vx layer l on x [m, d].
void Session::folded_cross_block(size_t l, float* x, size_t m) {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, M = c.n_latents;
  const bool bf16 = model_.encoder_math() == EncoderMath::kBF16;
  const k::Products prod = bf16 ? k::Products::kBF16 : k::Products::kF32;
  const size_t H = c.n_heads, dh = c.d_head, HM = H * M;
  const float* Z = B.Z.data();
  float* S = B.vx_s.data();
  const AttnBlockW& W = w.vx[l];
  const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(dh)));
  layer_norm_rows(W.ln_kv, c.ln_eps, Z, B.memn.data(), M, d);
  enc_linear(W.kv, B.memn.data(), B.memkv.data(), M);  // [M, 2d]: K | V
  const float* kv = B.memkv.data();
  float* kh = B.vx_kh.data();
  float* A = B.vx_a.data();
  float* ab = B.vx_ab.data();
  float* ut = B.vx_ut.data();
  float* at_p = B.vx_at_p.data();  // A [H*M, d] as panels of A^T
  float* ut_p = B.vx_ut_p.data();  // U [d, H*M] as panels of U^T
  for (size_t hd = 0; hd < H; ++hd) {
    // A rows (h, j) = s K_h[j] Wq_h; ab = s K_h bq_h
    for (size_t j = 0; j < M; ++j) std::memcpy(kh + j * dh, kv + j * 2 * d + hd * dh, dh * sizeof(float));
    k::gemm(kh, fw_->vx_wqt_p[l * H + hd].panels(), nullptr, A + hd * M * d, M, prod);
    for (size_t j = 0; j < M; ++j) {
      float* row = A + (hd * M + j) * d;
      for (size_t i = 0; i < d; ++i) row[i] *= scale;
      ab[hd * M + j] = W.q.b ? scale * k::dot(kh + j * dh, W.q.b + hd * dh, dh) : 0.0f;
    }
    // U[:, (h, j)] = Wout_h V_h[j], as U_h^T [M, d] = V_h Wout_h^T: rows
    // (h, j) of U^T, copied into its column panels
    for (size_t j = 0; j < M; ++j)
      std::memcpy(kh + j * dh, kv + j * 2 * d + d + hd * dh, dh * sizeof(float));
    if (bf16) {  // U^T rows (h, j) for pack_pairs_t
      k::gemm(kh, fw_->vx_wo_p[l * H + hd].panels(), nullptr, ut + hd * M * d, M, k::Products::kBF16);
      continue;
    }
    k::gemm(kh, fw_->vx_wo_p[l * H + hd].panels(), nullptr, ut, M);
    for (size_t j = 0; j < M; ++j) {
      const size_t row = hd * M + j;
      for (size_t c0 = 0; c0 < d; c0 += kKeyPanel)
        std::memcpy(ut_p + (c0 / kKeyPanel * HM + row) * kKeyPanel, ut + j * d + c0,
                    std::min(kKeyPanel, d - c0) * sizeof(float));
    }
  }
  layer_norm_rows(W.ln_q, c.ln_eps, x, B.rn.data(), m, d);
  if (bf16) {
    // A^T [d, H*M] and U^T [H*M, d] as bf16 pairs
    float* at = B.vx_at.data();
    for (size_t r = 0; r < HM; ++r)
      for (size_t i = 0; i < d; ++i) at[i * HM + r] = A[r * d + i];
    k::pack_pairs_t(at, d, HM, B.vx_at_q.data());
    k::pack_pairs_t(ut, HM, d, B.vx_ut_q.data());
    k::gemm(B.rn.data(), k::Panels::of_pairs(B.vx_at_q.data(), HM, d), ab, S, m, k::Products::kBF16);
    for (size_t i = 0; i < m * H; ++i) k::softmax(S + i * M, M);
    k::gemm(S, k::Panels::of_pairs(B.vx_ut_q.data(), d, HM), W.out.b, B.rtmp.data(), m, k::Products::kBF16);
  } else {
    for (size_t r = 0; r < HM; ++r)
      for (size_t i = 0; i < d; ++i) at_p[(r / kKeyPanel * d + i) * kKeyPanel + r % kKeyPanel] = A[r * d + i];
    k::gemm(B.rn.data(), k::Panels::of_f32(at_p, HM, d), ab, S, m);
    for (size_t i = 0; i < m * H; ++i) k::softmax(S + i * M, M);
    k::gemm(S, k::Panels::of_f32(ut_p, d, HM), W.out.b, B.rtmp.data(), m);
  }
  k::add(x, B.rtmp.data(), x, m * d);
}

// SeamModel.pointer_keys: keys [N + 2, d] = W_ptr cand.
void Session::pointer_keys() {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const int N = n_;
  const size_t d = c.d;
  const float* cand = B.cand.data();
  float* keys = grow(B.keys, (N + 2) * d);
  enc_linear(w.pointer, cand, keys, N + 2);
  trace("keys", keys, N + 2, d);
}

// SeamModel.prepare: every decoder layer's cross-attention K/V of the shape
// tokens, per head (keys transposed [d_head, M], values [M, d_head]).
void Session::prepare_decoder() {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, M = c.n_latents, dh = c.d_head;
  const float* Z = B.Z.data();
  float* Zn = grow(B.Zn, M * d);
  for (int l = 0; l < c.n_dec_layers; ++l) {
    layer_norm_rows(w.dec[l].ln_cross_z, c.ln_eps, Z, Zn, M, d);
    float* kv = B.memkv.data();
    enc_linear(w.dec[l].cross_kv, Zn, kv, M);  // [M, 2d]: K | V
    for (int hd = 0; hd < c.n_heads; ++hd) {
      float* kt = B.cross_kt.data() + (static_cast<size_t>(l) * c.n_heads + hd) * M * dh;
      float* vh = B.cross_v.data() + (static_cast<size_t>(l) * c.n_heads + hd) * M * dh;
      for (size_t j = 0; j < M; ++j)
        for (size_t i = 0; i < dh; ++i) {
          kt[i * M + j] = kv[j * 2 * d + hd * dh + i];
          vh[j * dh + i] = kv[j * 2 * d + d + hd * dh + i];
        }
    }
  }
}

// ---------------------------------------------------------------------------
// Decoder step (SeamModel.step)

const float* Session::forward(int token, int chain_pos, int pos) {
  const int lane = 0;
  return forward_rows(&token, &chain_pos, &lane, 1, pos);
}

const float* Session::forward_rows(const int* tokens, const int* chain_pos, const int* lanes, size_t m, int pos) {
  const ModelConfig& c = cfg_;
  const ModelWeights& w = model_.weights();
  Buffers& B = *b_;
  const size_t d = c.d, dh = c.d_head, M = c.n_latents, dff = static_cast<size_t>(c.ffn_mult) * d;
  const float scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(dh)));
  const size_t kt_lane = static_cast<size_t>(c.n_dec_layers) * c.n_heads * key_panels_floats(t_cap_, dh);
  const size_t v_lane = static_cast<size_t>(c.n_dec_layers) * t_cap_ * d;
  // Row i is sequence lanes[i]; every per-row operation below is the one a
  // single sequence gets (gemv_rows equals gemv row by row), so a lane's
  // numbers do not depend on the other rows.
  auto linear_rows = [m](const Linear& L, const float* X, float* Y) {
    if (m == 1) k::gemv(L.packed->panels(), X, L.b, Y);
    else k::gemv_rows(L.packed->panels(), X, L.b, Y, m);
  };
  float* x = B.x.data();
  // embed_inputs: start vector, or C[token] + chain_pos[min(k, max - 1)]
  for (size_t i = 0; i < m; ++i) {
    float* xi = x + i * d;
    if (tokens[i] < 0) {
      std::memcpy(xi, w.start, d * sizeof(float));
    } else {
      std::memcpy(xi, B.cand.data() + static_cast<size_t>(tokens[i]) * d, d * sizeof(float));
      if (chain_pos[i] >= 0) k::add(xi, w.chain_pos + std::min(chain_pos[i], c.chain_pos_max - 1) * d, xi, d);
    }
  }
  if (m == 1) trace("input_embedding", x, 1, d);
  float* xn = B.xn.data();
  for (int l = 0; l < c.n_dec_layers; ++l) {
    const DecoderLayerW& L = w.dec[l];
    // x <- x + SelfAttn_causal_RoPE(LN(x)); K/V straight into cache slot pos
    for (size_t i = 0; i < m; ++i) k::layer_norm(x + i * d, L.ln_self.gamma, L.ln_self.beta, c.ln_eps, xn + i * d, d);
    linear_rows(L.qkv, xn, B.qkv.data());
    for (size_t i = 0; i < m; ++i) {
      float* q = B.qkv.data() + i * 3 * d;
      k::rope_apply(q, c.n_heads, c.d_head, B.rope_cos.data(), B.rope_sin.data(), pos);
      k::rope_apply(q + d, c.n_heads, c.d_head, B.rope_cos.data(), B.rope_sin.data(), pos);
      for (size_t j = 0; j < d; ++j) q[j] *= scale;  // scores (q / sqrt(d_head)) . k
      for (int h = 0; h < c.n_heads; ++h) {
        const size_t lh = static_cast<size_t>(l) * c.n_heads + h;
        float* kp = B.ktcache.get() + lanes[i] * kt_lane + lh * key_panels_floats(t_cap_, dh);  // key panels
        float* vc = B.vcache.get() + lanes[i] * v_lane + lh * t_cap_ * dh;  // [t_cap, d_head]
        const size_t t = static_cast<size_t>(pos);
        float* panel = kp + (t / kKeyPanel) * dh * kKeyPanel;
        if (t % kKeyPanel == 0) std::memset(panel, 0, dh * kKeyPanel * sizeof(float));  // a fresh panel
        float* kcol = panel + t % kKeyPanel;
        for (size_t j = 0; j < dh; ++j) kcol[j * kKeyPanel] = q[d + h * dh + j];
        std::memcpy(vc + t * dh, q + 2 * d + h * dh, dh * sizeof(float));
        k::gemv(k::Panels::of_f32(kp, t + 1, dh), q + h * dh, nullptr, B.scores.data());
        attend_values(vc, t + 1, c.d_head, B.scores.data(), B.att.data() + i * d + h * dh);
      }
    }
    linear_rows(L.self_out, B.att.data(), B.tmp.data());
    k::add(x, B.tmp.data(), x, m * d);
    // x <- x + CrossAttn(LN(x), LN(Z)) with the precomputed K/V
    for (size_t i = 0; i < m; ++i)
      k::layer_norm(x + i * d, L.ln_cross_q.gamma, L.ln_cross_q.beta, c.ln_eps, xn + i * d, d);
    linear_rows(L.cross_q, xn, B.q.data());
    for (size_t i = 0; i < m; ++i) {
      float* q = B.q.data() + i * d;
      for (size_t j = 0; j < d; ++j) q[j] *= scale;
      for (int h = 0; h < c.n_heads; ++h) {
        const size_t lh = static_cast<size_t>(l) * c.n_heads + h;
        attend_head(q + h * dh, B.cross_kt.data() + lh * M * dh, M, B.cross_v.data() + lh * M * dh, M,
                    c.d_head, B.scores.data(), B.att.data() + i * d + h * dh);
      }
    }
    linear_rows(L.cross_out, B.att.data(), B.tmp.data());
    k::add(x, B.tmp.data(), x, m * d);
    // x <- x + FFN(LN(x))
    for (size_t i = 0; i < m; ++i) k::layer_norm(x + i * d, L.ln_ffn.gamma, L.ln_ffn.beta, c.ln_eps, xn + i * d, d);
    linear_rows(L.fc1, xn, B.hid.data());
    for (size_t i = 0; i < m; ++i) k::gelu(B.hid.data() + i * dff, B.hid.data() + i * dff, dff);
    linear_rows(L.fc2, B.hid.data(), B.tmp.data());
    k::add(x, B.tmp.data(), x, m * d);
    if (trace_ && m == 1) trace("dec." + std::to_string(l), x, 1, d);
  }
  for (size_t i = 0; i < m; ++i)
    k::layer_norm(x + i * d, w.dec_ln_out.gamma, w.dec_ln_out.beta, c.ln_eps, B.qout.data() + i * d, d);
  if (m == 1) trace("q", B.qout.data(), 1, d);
  return B.qout.data();
}

void Session::logits(const float* q, const uint32_t* ids, float* out, size_t n) const {
  k::gather_dot(q, b_->keys.data(), ids, out, n, static_cast<size_t>(n_) + 2, cfg_.d);
}

void Session::step_logits(const float* q, std::span<const uint32_t> ids, float* out) {
  logits_in(mask_, cues_.get(), q, ids, out);
}

void Session::logits_in(const DecodeMask& mask, Cues* cues, const float* q, std::span<const uint32_t> ids,
                        float* out) {
  logits(q, ids.data(), out, ids.size());
  if (!cfg_.cues) return;
  float* bonus = b_->cue_bonus.data();
  cues->bonus(q, ids, mask.cur(), mask.prev(), bonus);
  for (size_t i = 0; i < ids.size(); ++i) out[i] += bonus[i];
}

void Session::cue_features(std::span<const uint32_t> ids, float* out) {
  if (!cfg_.cues) throw Error(ErrorCode::kInvalidArgument, "cue_features: the model has no cue bonus (pointer.cues = 0)");
  cues_->features(ids, mask_.cur(), mask_.prev(), out);
}

void Session::cue_bonus(const float* q, std::span<const uint32_t> ids, float* out) {
  if (!cfg_.cues) throw Error(ErrorCode::kInvalidArgument, "cue_bonus: the model has no cue bonus (pointer.cues = 0)");
  cues_->bonus(q, ids, mask_.cur(), mask_.prev(), out);
}

// ---------------------------------------------------------------------------
// Decode mask (model/decode_mask.h) and the cue state it drives

void Session::mask_reset() {
  mask_.reset();
  if (cues_) cues_->reset();
}

std::span<const uint32_t> Session::mask_allowed() { return mask_.allowed(); }

void Session::mask_forbid(std::span<const std::array<int, 2>> edges) { forbid_in(mask_, cues_.get(), edges); }

void Session::forbid_in(DecodeMask& mask, Cues* cues, std::span<const std::array<int, 2>> edges) {
  if (!cues) {
    mask.forbid(edges);
    return;
  }
  std::vector<std::array<int, 3>> marked;
  mask.forbid(edges, &marked);
  for (const auto& [a, b, slot] : marked) cues->on_forbid(a, b, static_cast<uint32_t>(slot));
}

void Session::mask_push(int token) { push_in(mask_, cues_.get(), token); }

void Session::push_in(DecodeMask& mask, Cues* cues, int token) {
  const int from = mask.cur();
  const int slot = mask.push(token);
  if (slot >= 0 && cues) cues->on_edge(from, token - kVertexToken, static_cast<uint32_t>(slot));  // CueState.push: first emission only
}

namespace {
bool same_but_seed(const DecodeOptions& a, const DecodeOptions& b, int a_t_max, int b_t_max) {
  return a.greedy == b.greedy && (a.greedy || a.temperature == b.temperature) && a_t_max == b_t_max &&
         std::ranges::equal(a.forced_prefix, b.forced_prefix) &&
         std::ranges::equal(a.forbidden, b.forbidden);
}
}  // namespace

void Session::copy_lane_cache(int from, int to, int pos) {
  const ModelConfig& c = cfg_;
  const size_t dh = c.d_head, LH = static_cast<size_t>(c.n_dec_layers) * c.n_heads;
  const size_t kp_lh = key_panels_floats(t_cap_, dh), kt_lane = LH * kp_lh, v_lane = LH * t_cap_ * dh;
  const size_t kp_used = (static_cast<size_t>(pos) / kKeyPanel + 1) * dh * kKeyPanel;  // whole panels
  const size_t v_used = (static_cast<size_t>(pos) + 1) * dh;
  for (size_t lh = 0; lh < LH; ++lh) {
    std::memcpy(b_->ktcache.get() + to * kt_lane + lh * kp_lh, b_->ktcache.get() + from * kt_lane + lh * kp_lh,
                kp_used * sizeof(float));
    std::memcpy(b_->vcache.get() + to * v_lane + lh * t_cap_ * dh, b_->vcache.get() + from * v_lane + lh * t_cap_ * dh,
                v_used * sizeof(float));
  }
}

DecodeResult Session::decode(const DecodeOptions& opt) { return std::move(decode_lanes({&opt, 1})[0]); }

std::vector<DecodeResult> Session::decode_lanes(std::span<const DecodeOptions> opts) {
  const size_t K = opts.size();
  decode_rows_ = 0;
  if (K == 0) return {};
  if (K > static_cast<size_t>(lanes_))
    throw Error(ErrorCode::kInvalidArgument, "decode: " + std::to_string(K) + " sequences exceed the session's " +
                                                 std::to_string(lanes_) + " lanes");
  std::vector<int> t_maxes(K);
  for (size_t j = 0; j < K; ++j) {
    const DecodeOptions& opt = opts[j];
    const int t_max = opt.t_max > 0 ? opt.t_max : cfg_.t_max;
    if (t_max > t_cap_)
      throw Error(ErrorCode::kInvalidArgument, "decode: t_max " + std::to_string(t_max) +
                                                   " exceeds the session's KV cache of " + std::to_string(t_cap_));
    if (!opt.greedy && !(opt.temperature > 0))
      throw Error(ErrorCode::kInvalidArgument, "decode: temperature must be > 0 (or use greedy)");
    if (opt.forced_prefix.size() >= static_cast<size_t>(t_max))
      throw Error(ErrorCode::kInvalidArgument, "decode: the forced prefix of " +
                                                   std::to_string(opt.forced_prefix.size()) +
                                                   " tokens leaves no step of t_max " + std::to_string(t_max));
    t_maxes[j] = t_max;
  }
  // Sequences that have emitted the same tokens under the same options (all
  // but the seed) are in the same state: they form a group that is forwarded
  // once, on one KV-cache slot with one mask and cue state, and each member
  // draws from the group's logits with its own RNG. Members that draw
  // different tokens split off into groups of their own, with copies of the
  // state. Row i's numbers do not depend on the other rows (forward_rows), so
  // every sequence's result equals decode(options[j]) as before; a batch of
  // samples that agree (low temperature, a small part) costs about one
  // sequence. Group g uses KV-cache slot g, with the Session's own mask and
  // cues for g = 0 (always the group of sequence 0, its first member) and
  // copies for the others.
  struct Group {
    std::vector<int> members;  // sequence indices, ascending
    int in_tok = -1, in_pos = -1;
    bool done = false;
  };
  std::vector<DecodeMask> masks(K - 1);
  std::vector<std::unique_ptr<Cues>> cue_copies(K - 1);
  auto mask_of = [&](int slot) { return slot == 0 ? &mask_ : &masks[slot - 1]; };
  auto cues_of = [&](int slot) { return slot == 0 ? cues_.get() : cue_copies[slot - 1].get(); };
  std::vector<Group> groups;
  groups.reserve(K);
  std::vector<Pcg32> rngs;
  rngs.reserve(K);
  std::vector<DecodeResult> out(K);
  for (size_t j = 0; j < K; ++j) {
    rngs.emplace_back(opts[j].seed, kDecodeStream);
    out[j].tokens.reserve(t_maxes[j]);
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& gr) {
      return same_but_seed(opts[gr.members[0]], opts[j], t_maxes[gr.members[0]], t_maxes[j]);
    });
    if (g != groups.end()) {
      g->members.push_back(static_cast<int>(j));
      continue;
    }
    const int slot = static_cast<int>(groups.size());
    groups.emplace_back().members = {static_cast<int>(j)};
    if (slot > 0) {
      masks[slot - 1] = mask_;
      if (cues_) cue_copies[slot - 1] = std::make_unique<Cues>(*cues_);
    }
    mask_of(slot)->reset();
    if (Cues* cu = cues_of(slot)) cu->reset();
    forbid_in(*mask_of(slot), cues_of(slot), opts[j].forbidden);
  }
  std::vector<int> tok_in(K), pos_in(K), row_slot(K), picked(K);
  std::vector<int> touched, stay;  // per row: the groups of this step's tokens
  float* lg = b_->logits.data();
  for (int t = 0;; ++t) {
    size_t m = 0;
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const Group& g = groups[gi];
      if (g.done) continue;
      tok_in[m] = g.in_tok;
      pos_in[m] = g.in_pos;
      row_slot[m] = static_cast<int>(gi);
      ++m;
    }
    if (m == 0) break;
    decode_rows_ += static_cast<int64_t>(m);
    const float* qrows = forward_rows(tok_in.data(), pos_in.data(), row_slot.data(), m, t);
    for (size_t i = 0; i < m; ++i) {
      const int slot = row_slot[i];
      const size_t gi = static_cast<size_t>(slot);
      const DecodeOptions& opt = opts[groups[gi].members[0]];
      DecodeMask& mask = *mask_of(slot);
      const std::span<const uint32_t> ids = mask.allowed();
      if (static_cast<size_t>(t) < opt.forced_prefix.size()) {
        // A kept seam: emitted as given; the model only reads it (no draw).
        const int tok = opt.forced_prefix[t];
        if (tok < 0 || !std::binary_search(ids.begin(), ids.end(), static_cast<uint32_t>(tok)) || tok == kEOS)
          throw Error(ErrorCode::kInvalidArgument, "decode: forced token " + std::to_string(tok) + " at step " +
                                                       std::to_string(t) + " is not allowed there");
        for (int j : groups[gi].members) picked[j] = tok;
      } else {
        logits_in(mask, cues_of(slot), qrows + i * cfg_.d, ids, lg);
        for (int j : groups[gi].members) {
          size_t pick;
          if (cfg_.group_stop) {
            const double u = opt.greedy ? 0.0 : rngs[j].next_double();
            pick = draw_grouped(ids.data(), lg, ids.size(), opt.temperature, u, opt.greedy, cfg_.eoc_bias,
                                cfg_.eos_bias);
          } else {
            pick = opt.greedy ? argmax_first(lg, ids.size())
                              : draw_categorical(lg, ids.size(), opt.temperature, rngs[j].next_double());
          }
          picked[j] = static_cast<int>(ids[pick]);
        }
      }
      // Members that drew another token than the first member leave, one new
      // group per token, with a copy of the state before this token.
      std::vector<int>& mem = groups[gi].members;
      const int tok0 = picked[mem[0]];
      touched.assign(1, slot);
      if (std::any_of(mem.begin(), mem.end(), [&](int j) { return picked[j] != tok0; })) {
        stay.clear();
        for (int j : mem) {
          if (picked[j] == tok0) {
            stay.push_back(j);
            continue;
          }
          auto it = std::find_if(touched.begin() + 1, touched.end(),
                                 [&](int g2) { return picked[groups[g2].members[0]] == picked[j]; });
          if (it != touched.end()) {
            groups[*it].members.push_back(j);
            continue;
          }
          const int ns = static_cast<int>(groups.size());  // its slot: groups <= K
          groups.emplace_back().members = {j};
          masks[ns - 1] = mask;
          if (Cues* cu = cues_of(slot)) cue_copies[ns - 1] = std::make_unique<Cues>(*cu);
          copy_lane_cache(slot, ns, t);
          touched.push_back(ns);
        }
        mem.swap(stay);
      }
      for (int g2 : touched) {
        Group& g = groups[g2];
        const int tok = picked[g.members[0]];
        DecodeMask& gm = *mask_of(g2);
        push_in(gm, cues_of(g2), tok);
        g.in_tok = tok;
        g.in_pos = tok >= kVertexToken ? gm.chain_pos() : -1;
        if (tok == kEOS || t + 1 >= t_maxes[g.members[0]]) g.done = true;
        for (int j : g.members) out[j].tokens.push_back(tok);
      }
    }
  }
  for (size_t j = 0; j < K; ++j) {
    DecodeResult& r = out[j];
    r.hit_t_max = !r.tokens.empty() && r.tokens.back() != kEOS && static_cast<int>(r.tokens.size()) >= t_maxes[j];
  }
  return out;
}

}  // namespace seamgen
