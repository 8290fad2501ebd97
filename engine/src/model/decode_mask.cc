// DecodeMask: trainer/masks.py MaskState over a 1-ring CSR.
#include "model/decode_mask.h"

#include "seams/seams.h"

namespace seamgen {

void DecodeMask::bind(int n, const uint32_t* offsets, const uint32_t* indices) {
  n_ = n;
  offsets_ = offsets;
  indices_ = indices;
  const uint32_t E = offsets[n];
  // Twin slots: the slot of (w, v) for the slot of (v, w).
  twin_.assign(E, -1);
  for (int v = 0; v < n; ++v)
    for (uint32_t s = offsets[v]; s < offsets[v + 1]; ++s) {
      const uint32_t w = indices[s];
      for (uint32_t t = offsets[w]; t < offsets[w + 1]; ++t)
        if (indices[t] == static_cast<uint32_t>(v)) {
          twin_[s] = static_cast<int>(t);
          break;
        }
    }
  used_.assign(E, 0);
  free_deg_.assign(n, 0);
  allowed_.resize(static_cast<size_t>(n) + 2);
  reset();
}

void DecodeMask::reset() {
  for (int v = 0; v < n_; ++v) free_deg_[v] = static_cast<int>(offsets_[v + 1] - offsets_[v]);
  std::fill(used_.begin(), used_.end(), 0);
  cur_ = prev_ = chain_pos_ = -1;
  ended_ = false;
}

std::span<const uint32_t> DecodeMask::allowed() {
  uint32_t* ids = allowed_.data();
  size_t n = 0;
  if (ended_) return {ids, 0};
  if (cur_ < 0) {  // chain start: [EOS] + every vertex with an un-emitted edge
    ids[n++] = static_cast<uint32_t>(kEOS);
    for (int v = 0; v < n_; ++v)
      if (free_deg_[v] > 0) ids[n++] = static_cast<uint32_t>(v) + static_cast<uint32_t>(kVertexToken);
    return {ids, n};
  }
  if (chain_pos_ > 0) {  // a chain has at least one edge: no [EOC]/[EOS] after its first vertex
    ids[n++] = static_cast<uint32_t>(kEOC);
    ids[n++] = static_cast<uint32_t>(kEOS);
  }
  const size_t first = n;
  for (uint32_t s = offsets_[cur_]; s < offsets_[cur_ + 1]; ++s) {
    const int w = static_cast<int>(indices_[s]);
    if (w == prev_ || used_[s]) continue;
    // insertion in ascending order (a 1-ring has ~6 entries)
    const uint32_t id = static_cast<uint32_t>(w) + static_cast<uint32_t>(kVertexToken);
    size_t i = n++;
    while (i > first && ids[i - 1] > id) {
      ids[i] = ids[i - 1];
      --i;
    }
    ids[i] = id;
  }
  return {ids, n};
}

bool DecodeMask::mark(int a, int b, int* slot) {
  for (uint32_t s = offsets_[a]; s < offsets_[a + 1]; ++s) {
    if (static_cast<int>(indices_[s]) != b) continue;
    if (used_[s]) return false;
    used_[s] = 1;
    if (twin_[s] >= 0) used_[twin_[s]] = 1;
    --free_deg_[a];
    --free_deg_[b];
    *slot = static_cast<int>(s);
    return true;
  }
  return false;
}

void DecodeMask::forbid(std::span<const std::array<int, 2>> edges, std::vector<std::array<int, 3>>* marked) {
  int slot = -1;
  for (const auto& [a, b] : edges)
    if (a >= 0 && b >= 0 && a < n_ && b < n_ && mark(a, b, &slot) && marked) marked->push_back({a, b, slot});
}

int DecodeMask::push(int token) {
  if (token == kEOS || token == kEOC) {
    ended_ = token == kEOS;
    cur_ = prev_ = chain_pos_ = -1;
    return -1;
  }
  const int v = token - kVertexToken;
  int slot = -1;  // set by mark() only when {cur, v} is emitted now
  if (cur_ >= 0) mark(cur_, v, &slot);
  prev_ = cur_;
  cur_ = v;
  ++chain_pos_;
  return slot;
}

}  // namespace seamgen
