// Session::Cues: the pointer's geometric cue bonus (models with pointer.cues
// = 1), the C++ mirror of trainer/cues.py (CueTables, CueState) and of
// SeamModel.cue_bonus. Internal to the engine (model_session.cc,
// model_cues.cc).
//
// Static tables, per part, float64, from the positions the encoders see (the
// PartInput's float32 positions widened) and the part's faces; per-step
// state (remaining sharp work per vertex and in total, visited vertices),
// advanced from Session::mask_push when an edge is first emitted. Every
// buffer is sized in build(); features() and bonus() never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "model/model.h"

namespace seamgen {

struct Session::Cues {
  // With a model without the cue bonus (vertex crease features only), the
  // static tables alone: hidden = dim = 0, and features() / bonus() are not
  // to be called.
  explicit Cues(const Model& model);

  // Static tables of a part: N vertices, CSR 1-ring (ring_offsets [N + 1],
  // ring), positions [N, 3] and faces [F, 3]. Sizes the scratch for N + 2
  // candidates. Also resets the state.
  void build(int n, const uint32_t* ring_offsets, const uint32_t* ring, const float* positions,
             const int* faces, int n_faces);
  // State at the start of a sequence: sfree = sdeg, S_free = S_total, nothing visited.
  void reset();
  // Edge {c, w} (ring slot `slot` of c) emitted for the first time.
  void on_edge(int c, int w, uint32_t slot);
  // Edge {c, w} forbidden (DecodeOptions::forbidden): it can never be
  // emitted, so its sharp work leaves sfree and S_free (nothing is visited).
  void on_forbid(int c, int w, uint32_t slot);

  // The vertex stream's crease features of vertex v (trainer/cues.py
  // vertex_cue_features), as float32: maxth, sdeg / 4, bnd, ssdeg / 4.
  void vertex_features(int v, float* out) const;

  // Features [ids.size(), 16] of the allowed list under the mask state
  // (cur, prev: current and previous vertex, -1 if none).
  void features(std::span<const uint32_t> ids, int cur, int prev, float* out);
  // bonus[i] = <A q + a, W2 silu(W1 f_i + b1) + b2>, computed as
  // <W2^T r, silu(W1 f_i + b1)> + <r, b2> with r = A q + a (the same sum,
  // reassociated: one [hidden] vector per step instead of a [cue_dim]
  // product per candidate). At a chain start, where every free vertex is a
  // candidate, W1 f_v + b1 of vertex v is its per-vertex part `zstart`
  // (kept up to date by reset / on_edge) plus g_left W1[:, 15]: one
  // multiply-add per hidden unit instead of the 16-wide product. Uses the
  // scratch; `out` may be the caller's.
  void bonus(const float* q, std::span<const uint32_t> ids, int cur, int prev, float* out);

  // --- weights
  const Model& model;
  int hidden = 0, dim = 0;
  const std::vector<float>& w2t;  // cue_mlp2.weight transposed, [hidden, cue_dim], f32 (Model::folded())
  const std::vector<float>& w1t;  // cue_mlp1.weight transposed, [16, hidden], f32 (Model::folded())
  std::vector<float> b1;   // cue_mlp1.bias [hidden]

  // --- static tables
  int n = 0;
  const uint32_t* ro = nullptr;   // the Session's CSR (valid while the part is encoded)
  const uint32_t* ring = nullptr;
  std::vector<double> P;          // [N, 3]
  // per ring slot s (edge {v, ring[s]}): whether it is an edge of some face,
  // theta, sign, boundary and sharp of that undirected edge (0 / 1 / 0 / 0
  // when it is no face's edge: trainer/cues.py ring_eid = -1)
  std::vector<uint8_t> slot_edge;
  std::vector<double> slot_theta, slot_sign, slot_bnd, slot_sharp;
  std::vector<double> maxth, sdeg, vbnd;  // per vertex
  std::vector<double> ssdeg;              // per vertex: sum of sign * sharp over its ring slots
  double s_total = 0;

  // --- state
  std::vector<double> sfree;
  double s_free = 0;
  std::vector<uint8_t> visited;
  // chain-start pre-activation of each vertex without the g_left term:
  // b1 + W1 [1, 0, .., 0, maxth, sdeg/4, bnd, visited, sfree/4, 0] (float32
  // features, summed in feature order), [N, hidden]
  std::vector<float> zstart;
  void update_zstart(int v);

  // --- scratch (N + 2 candidates)
  std::vector<int32_t> first_slot;  // [N], -1; features() of a high-valence vertex: w -> its first ring slot
  std::vector<float> feats;   // [N + 2, 16]
  std::vector<float> hid;     // [N + 2, hidden]
  std::vector<float> r, s;    // [cue_dim], [hidden]
  // build() only
  struct Incidence {
    int lo, hi, face, opp;
  };
  std::vector<Incidence> inc;
  std::vector<double> fnormal;  // [F, 3]
  std::vector<int64_t> ekey;    // unique edges lo * N + hi, ascending
  std::vector<double> etheta, esign, ebnd, esharp;
};

}  // namespace seamgen
