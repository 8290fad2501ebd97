// The pointer's cue bonus (trainer/cues.py, SAMPLING.md "Cue features"): the
// static per-part tables, the per-step state and the features + MLP of the
// allowed candidates. Each step mirrors the trainer/cues.py code it names.
#include "model/model_cues.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "base/error.h"
#include "model/folded_weights.h"
#include "seamgen/kernels/kernels.h"
#include "seams/seams.h"

namespace seamgen {

namespace k = seamgen::kernels;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSharpLo = kPi / 9.0;        // 20 degrees
constexpr double kSharpW = 2.0 * kPi / 9.0;   // 1 at 60 degrees

double sharpness(double theta) { return std::clamp((theta - kSharpLo) / kSharpW, 0.0, 1.0); }

// Y[m, out] = X[m, in] W^T + b with the Model's packed weights.
void linear_packed(const Linear& L, const float* X, float* Y, size_t m) {
  if (m == 0) return;
  if (m == 1) k::gemv(L.packed->panels(), X, L.b, Y);
  else k::gemm(X, L.packed->panels(), L.b, Y, m);
}

}  // namespace

Session::Cues::Cues(const Model& m) : model(m), w2t(m.folded().cue_w2t), w1t(m.folded().cue_w1t) {
  const ModelConfig& c = m.config();
  const ModelWeights& w = m.weights();
  if (!c.cues) return;  // static tables only (vertex crease features)
  hidden = c.cue_hidden;
  dim = c.cue_dim;
  b1.assign(w.cue_mlp1.b, w.cue_mlp1.b + hidden);
  r.resize(dim);
  s.resize(hidden);
}

// CueTables.__init__
void Session::Cues::build(int n_vertices, const uint32_t* ring_offsets, const uint32_t* ring_ids,
                          const float* positions, const int* faces, int n_faces) {
  n = n_vertices;
  ro = ring_offsets;
  ring = ring_ids;
  const size_t N = n, E = ro[N], F = n_faces;
  P.resize(3 * N);
  for (size_t i = 0; i < 3 * N; ++i) P[i] = positions[i];
  // face normals n_f = normalize(cross(P[b] - P[a], P[c] - P[a])), 0 if shorter than 1e-20
  fnormal.resize(3 * F);
  for (size_t f = 0; f < F; ++f) {
    const double* a = &P[3 * faces[3 * f]];
    const double* b = &P[3 * faces[3 * f + 1]];
    const double* c = &P[3 * faces[3 * f + 2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double cr[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double ln = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    for (int j = 0; j < 3; ++j) fnormal[3 * f + j] = ln >= 1e-20 ? cr[j] / std::max(ln, 1e-300) : 0.0;
  }
  // face-edge incidences (key, face, opposite vertex), by key then face
  inc.resize(3 * F);
  for (size_t f = 0; f < F; ++f)
    for (int j = 0; j < 3; ++j) {
      const int a = faces[3 * f + j], b = faces[3 * f + (j + 1) % 3], o = faces[3 * f + (j + 2) % 3];
      inc[3 * f + j] = {std::min(a, b), std::max(a, b), static_cast<int>(f), o};
    }
  std::stable_sort(inc.begin(), inc.end(), [](const Incidence& x, const Incidence& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.face < y.face;
  });
  ekey.clear();
  etheta.clear();
  esign.clear();
  ebnd.clear();
  esharp.clear();
  for (size_t i = 0; i < inc.size();) {
    size_t j = i;
    while (j < inc.size() && inc[j].lo == inc[i].lo && inc[j].hi == inc[i].hi) ++j;
    const size_t count = j - i;
    double theta = 0, sign = 1, bnd = count == 1 ? 1.0 : 0.0;
    if (count == 2) {
      const double* n1 = &fnormal[3 * inc[i].face];
      const double* n2 = &fnormal[3 * inc[i + 1].face];
      const bool ok = (std::fabs(n1[0]) + std::fabs(n1[1]) + std::fabs(n1[2])) > 0 &&
                      (std::fabs(n2[0]) + std::fabs(n2[1]) + std::fabs(n2[2])) > 0;
      const double dot = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
      theta = ok ? std::acos(std::clamp(dot, -1.0, 1.0)) : 0.0;
      const double* po = &P[3 * inc[i + 1].opp];
      const double* pa = &P[3 * inc[i].lo];
      const double side = n1[0] * (po[0] - pa[0]) + n1[1] * (po[1] - pa[1]) + n1[2] * (po[2] - pa[2]);
      sign = side > 0 ? -1.0 : 1.0;  // concave: -1
    }
    ekey.push_back(static_cast<int64_t>(inc[i].lo) * n + inc[i].hi);
    etheta.push_back(theta);
    esign.push_back(sign);
    ebnd.push_back(bnd);
    esharp.push_back(sharpness(theta));
    i = j;
  }
  // per ring slot -> its undirected edge; per vertex maxth, sdeg, bnd
  slot_edge.assign(E, 0);
  slot_theta.assign(E, 0.0);
  slot_sign.assign(E, 1.0);
  slot_bnd.assign(E, 0.0);
  slot_sharp.assign(E, 0.0);
  maxth.assign(N, 0.0);
  sdeg.assign(N, 0.0);
  vbnd.assign(N, 0.0);
  ssdeg.assign(N, 0.0);
  for (size_t v = 0; v < N; ++v) {
    double mt = 0, sd = 0, bd = 0, ss = 0;
    for (uint32_t sl = ro[v]; sl < ro[v + 1]; ++sl) {
      const int64_t u = ring[sl];
      const int64_t key = std::min<int64_t>(v, u) * n + std::max<int64_t>(v, u);
      const auto it = std::lower_bound(ekey.begin(), ekey.end(), key);
      if (it != ekey.end() && *it == key) {
        const size_t e = it - ekey.begin();
        slot_edge[sl] = 1;
        slot_theta[sl] = etheta[e];
        slot_sign[sl] = esign[e];
        slot_bnd[sl] = ebnd[e];
        slot_sharp[sl] = esharp[e];
      }
      mt = std::max(mt, slot_theta[sl]);
      sd += slot_sharp[sl];
      ss += slot_sign[sl] * slot_sharp[sl];
      bd = std::max(bd, slot_bnd[sl]);
    }
    if (ro[v + 1] > ro[v]) {
      maxth[v] = mt / kPi;
      sdeg[v] = sd;
      vbnd[v] = bd > 0 ? 1.0 : 0.0;
    }
    ssdeg[v] = ss;
  }
  double tot = 0;
  for (double x : esharp) tot += x;  // ascending key order
  s_total = tot;
  sfree.resize(N);
  visited.resize(N);
  first_slot.assign(N, -1);
  feats.resize((N + 2) * kCueFeatures);
  hid.resize((N + 2) * static_cast<size_t>(hidden));
  zstart.resize(N * static_cast<size_t>(hidden));
  reset();
}

// vertex_cue_features (np.add.at over the ring slots in order, as above)
void Session::Cues::vertex_features(int v, float* out) const {
  out[0] = static_cast<float>(maxth[v]);
  out[1] = static_cast<float>(sdeg[v] / 4.0);
  out[2] = static_cast<float>(vbnd[v]);
  out[3] = static_cast<float>(ssdeg[v] / 4.0);
}

void Session::Cues::reset() {
  std::copy(sdeg.begin(), sdeg.end(), sfree.begin());
  s_free = s_total;
  std::fill(visited.begin(), visited.end(), 0);
  for (int v = 0; v < n; ++v) update_zstart(v);
}

// b1 + W1 f for the chain-start features of v without [15] (the same float32
// values as features(): [0] = 1, [10..14] the vertex block)
void Session::Cues::update_zstart(int v) {
  if (hidden == 0) return;  // no cue bonus
  const float f10 = static_cast<float>(maxth[v]), f11 = static_cast<float>(sdeg[v] / 4.0),
              f12 = static_cast<float>(vbnd[v]), f13 = visited[v] ? 1.0f : 0.0f,
              f14 = static_cast<float>(sfree[v] / 4.0);
  float* z = &zstart[static_cast<size_t>(v) * hidden];
  const size_t H = hidden;
  const float* w = w1t.data();
  for (size_t j = 0; j < H; ++j)
    z[j] = b1[j] + w[0 * H + j] + w[10 * H + j] * f10 + w[11 * H + j] * f11 + w[12 * H + j] * f12 +
           w[13 * H + j] * f13 + w[14 * H + j] * f14;
}

// CueState.push (the caller has checked that {c, w} is not yet emitted)
void Session::Cues::on_edge(int c, int w, uint32_t slot) {
  const double sh = slot_edge[slot] ? slot_sharp[slot] : 0.0;
  sfree[c] -= sh;
  sfree[w] -= sh;
  s_free -= sh;
  visited[c] = 1;
  visited[w] = 1;
  update_zstart(c);
  update_zstart(w);
}

void Session::Cues::on_forbid(int c, int w, uint32_t slot) {
  const double sh = slot_edge[slot] ? slot_sharp[slot] : 0.0;
  sfree[c] -= sh;
  sfree[w] -= sh;
  s_free -= sh;
  update_zstart(c);
  update_zstart(w);
}

// CueState.features
void Session::Cues::features(std::span<const uint32_t> ids, int cur, int prev, float* out) {
  const double g_left = s_total > 0 ? s_free / s_total : 0.0;
  const float g = static_cast<float>(g_left);
  auto vertex_block = [&](float* f, int v) {
    f[10] = static_cast<float>(maxth[v]);
    f[11] = static_cast<float>(sdeg[v] / 4.0);
    f[12] = static_cast<float>(vbnd[v]);
    f[13] = visited[v] ? 1.0f : 0.0f;
    f[14] = static_cast<float>(sfree[v] / 4.0);
  };
  const size_t K = ids.size();
  std::memset(out, 0, K * kCueFeatures * sizeof(float));
  if (cur < 0) {  // chain start: vertices and [EOS]
    for (size_t i = 0; i < K; ++i) {
      float* f = out + i * kCueFeatures;
      f[15] = g;
      const uint32_t id = ids[i];
      if (id >= static_cast<uint32_t>(kVertexToken)) {
        f[0] = 1.0f;
        vertex_block(f, static_cast<int>(id) - kVertexToken);
      } else if (id == static_cast<uint32_t>(kEOS)) {
        f[3] = 1.0f;
      }
    }
    return;
  }
  const int c = cur;
  const double* pc = &P[3 * static_cast<size_t>(c)];
  double d1[3] = {0, 0, 0}, n1 = 0;
  if (prev >= 0) {
    const double* pp = &P[3 * static_cast<size_t>(prev)];
    for (int j = 0; j < 3; ++j) d1[j] = pc[j] - pp[j];
    n1 = std::sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
  }
  // edge_of(c, w): the first ring slot of c holding w. Scanned per
  // candidate for a usual vertex; a table for one with a long ring (the hub
  // of a fan: thousands of candidates, each scan as long).
  constexpr uint32_t kLongRing = 32;
  const bool table = ro[c + 1] - ro[c] > kLongRing;
  if (table)
    for (uint32_t sl = ro[c + 1]; sl-- > ro[c];) first_slot[ring[sl]] = static_cast<int32_t>(sl);
  auto set_edge = [&](float* f, uint32_t sl) {
    if (!slot_edge[sl]) return;
    f[4] = static_cast<float>(slot_theta[sl] / kPi);
    f[5] = static_cast<float>(slot_sign[sl] * slot_theta[sl] / kPi);
    f[6] = static_cast<float>(slot_bnd[sl]);
    f[9] = static_cast<float>(slot_sharp[sl]);
  };
  for (size_t i = 0; i < K; ++i) {
    float* f = out + i * kCueFeatures;
    f[15] = g;
    const uint32_t id = ids[i];
    if (id < static_cast<uint32_t>(kVertexToken)) {  // [EOC] / [EOS] inside a chain: block of c
      f[id == static_cast<uint32_t>(kEOC) ? 2 : 3] = 1.0f;
      vertex_block(f, c);
      continue;
    }
    const int w = static_cast<int>(id) - kVertexToken;
    f[1] = 1.0f;
    vertex_block(f, w);
    if (table) {
      if (first_slot[w] >= 0) set_edge(f, static_cast<uint32_t>(first_slot[w]));
    } else {
      for (uint32_t sl = ro[c]; sl < ro[c + 1]; ++sl)  // edge_of: first ring entry w
        if (static_cast<int>(ring[sl]) == w) {
          set_edge(f, sl);
          break;
        }
    }
    if (prev >= 0) {
      f[7] = 1.0f;
      const double* pw = &P[3 * static_cast<size_t>(w)];
      const double d2[3] = {pw[0] - pc[0], pw[1] - pc[1], pw[2] - pc[2]};
      const double n2 = std::sqrt(d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]);
      if (n1 >= 1e-20 && n2 >= 1e-20)
        f[8] = static_cast<float>((d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]) / (n1 * n2));
    }
  }
  if (table)
    for (uint32_t sl = ro[c]; sl < ro[c + 1]; ++sl) first_slot[ring[sl]] = -1;
}

// SeamModel.cue_bonus: <A q + a, W2 silu(W1 f + b1) + b2>
void Session::Cues::bonus(const float* q, std::span<const uint32_t> ids, int cur, int prev, float* out) {
  const ModelWeights& w = model.weights();
  const size_t K = ids.size();
  if (K == 0) return;
  float* h = hid.data();
  const size_t H = hidden;
  if (cur < 0) {  // chain start: every free vertex, from its zstart row
    const float g = static_cast<float>(s_total > 0 ? s_free / s_total : 0.0);
    const float* w15 = w1t.data() + 15 * H;
    for (size_t i = 0; i < K; ++i) {
      float* hrow = h + i * H;
      if (ids[i] >= static_cast<uint32_t>(kVertexToken)) {
        const float* z = &zstart[static_cast<size_t>(ids[i] - kVertexToken) * H];
        for (size_t j = 0; j < H; ++j) hrow[j] = z[j] + w15[j] * g;
      } else {  // [EOS]
        float* f = feats.data();
        features(ids.subspan(i, 1), cur, prev, f);
        for (size_t j = 0; j < H; ++j) {
          float acc = b1[j];
          for (int c = 0; c < kCueFeatures; ++c) acc += w1t[c * H + j] * f[c];
          hrow[j] = acc;
        }
      }
    }
  } else {
    features(ids, cur, prev, feats.data());
    linear_packed(w.cue_mlp1, feats.data(), h, K);  // [K, hidden]
  }
  k::silu(h, h, K * hidden);
  linear_packed(w.cue_q, q, r.data(), 1);  // r = A q + a  [cue_dim]
  k::gemv(w2t.data(), r.data(), nullptr, s.data(), hidden, dim);  // s = W2^T r  [hidden]
  const float c0 = k::dot(r.data(), w.cue_mlp2.b, dim);           // <r, b2>
  k::gemv(h, s.data(), nullptr, out, K, hidden);                  // <s, h_i>
  for (size_t i = 0; i < K; ++i) out[i] += c0;
}

}  // namespace seamgen
