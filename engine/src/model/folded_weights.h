// seamgen — constants derived from a Model's weights (folded attention,
// transposed Fourier and cue matrices): built once per Model, on the first
// Session (the embedded default model's folds were made at build time and
// are taken in place), and read by every Session on every thread
// (Model::folded()).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "seamgen/kernels/kernels.h"
#include "seamgen/prepacked.h"

namespace seamgen {

class Model;

struct FoldedWeights {
  // The Fourier matrices transposed, [6, F] (sincos_features' layout).
  std::vector<float> vert_bt, point_bt;
  // Folded shape -> vertex attention (model_session.cc, fold_vx_attention):
  // per vx layer and head, Wq_h^T and Wout[:, h] as [d, d_head] (vx_wqt,
  // vx_wo: one after the other), packed on first use.
  std::vector<float> vx_wqt, vx_wo;
  std::vector<kernels::PackedMatrix> vx_wqt_p, vx_wo_p;
  // Folded point cross-attention (fold_point_attention): the score matrix
  // [H*M, d] (pt_a, packed on first use) and its bias [H*M], and the value
  // rows Wv_h [d_head, d] of kv packed per head.
  std::vector<float> pt_a, pt_ab;
  kernels::PackedMatrix pt_a_p;
  std::vector<kernels::PackedMatrix> pt_wv_p;
  // Cue models: cue_mlp2.weight transposed [hidden, cue_dim] and
  // cue_mlp1.weight transposed [16, hidden], f32.
  std::vector<float> cue_w2t, cue_w1t;
};

// Builds them (model_session.cc).
std::unique_ptr<FoldedWeights> fold_weights(const Model& model);
// The same with the folded matrices (and the score bias) taken in place from
// a prefolded sidecar made by seamgen_prefold for this model's weights file
// (`bytes` must outlive the result); nullptr when an entry is missing or
// does not match, so the caller folds instead.
std::unique_ptr<FoldedWeights> fold_weights_prebuilt(const Model& model, std::span<const uint8_t> bytes);
// The sidecar entries of fold_weights' result (seamgen_prefold): per folded
// matrix its f32 panels (layout 0) and pairs (layout 2), the score bias as
// the f32 panels of an [H*M, 1] matrix.
std::vector<weights::PrepackedEntry> prefolded_entries(const FoldedWeights& f);

}  // namespace seamgen
