// seamgen — the decoding grammar's candidate mask over one part
// (trainer/masks.py MaskState; trainer/SAMPLING.md, "Masks").
//
// Candidate ids: [EOC] = 0, [EOS] = 1, vertex v -> v + 2. At a chain start:
// [EOS] + every vertex with an un-emitted incident edge. After a vertex c:
// [EOC] + [EOS] (unless c is the chain's first vertex) + c's 1-ring minus
// the previous vertex and minus the edges emitted so far. After [EOS]:
// nothing. Allowed lists are ascending.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace seamgen {

class DecodeMask {
 public:
  // The part's 1-ring CSR (offsets [n + 1], indices), kept by pointer: both
  // must stay valid while the mask is used. Resets the state.
  void bind(int n, const uint32_t* offsets, const uint32_t* indices);
  void reset();
  // Allowed candidate ids, ascending (at most n + 2); valid until the next call.
  std::span<const uint32_t> allowed();
  // Advances by one emitted token (no validity check). Returns the ring
  // slot (of the current vertex) of the edge this step emits for the first
  // time, or -1 (a control token, a chain's first vertex, an edge emitted
  // before).
  int push(int token);
  // Marks undirected edges (vertex pairs) as emitted without emitting them
  // (DecodeOptions::forbidden); pairs that are no 1-ring edge are ignored.
  // With `marked`, appends (a, b, ring slot of a) of each edge newly marked.
  void forbid(std::span<const std::array<int, 2>> edges, std::vector<std::array<int, 3>>* marked = nullptr);

  int cur() const { return cur_; }              // current vertex, -1 at a chain start
  int prev() const { return prev_; }            // previous vertex of the chain, -1 if none
  int chain_pos() const { return chain_pos_; }  // chain-local position of cur (0 = first)
  bool ended() const { return ended_; }

 private:
  bool mark(int a, int b, int* slot);  // emits {a, b} if not yet; its slot of a
  int n_ = 0;
  const uint32_t* offsets_ = nullptr;
  const uint32_t* indices_ = nullptr;
  std::vector<int> twin_;          // ring slot of the reverse edge (-1 if none)
  std::vector<uint8_t> used_;      // per ring slot: edge emitted
  std::vector<int> free_deg_;      // per vertex: incident edges not yet emitted
  std::vector<uint32_t> allowed_;  // n + 2
  int cur_ = -1, prev_ = -1, chain_pos_ = -1;
  bool ended_ = false;
};

}  // namespace seamgen
