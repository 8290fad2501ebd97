// seamgen — seams and their ChainingSeams serialisation (MeshTailor §3.2,
// supplement B, Algorithm 2).
//
//   seam edges ──trace_chains──► chains (vertex walks; loops have v_1 = v_T)
//              ──canonical_order──► loops first, largest patch first, area
//                                   balance; then open chains by length
//              ──tokens_from_chains──► [EOC]=0, [EOS]=1, vertex v → v+2
//
// Every choice below depends on geometry only (positions, lengths, areas),
// never on vertex ids, so renumbering a mesh renumbers its sequence and
// changes nothing else.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

constexpr int kEOC = 0;
constexpr int kEOS = 1;
constexpr int kVertexToken = 2;  // token of vertex v is v + kVertexToken

struct Chain {
  std::vector<int> verts;  // mesh vertex ids; a loop repeats its first vertex last
  bool loop = false;
  size_t num_edges() const { return verts.empty() ? 0 : verts.size() - 1; }
};

// Seams from UVs: an interior edge is a seam when its two triangles disagree
// on the UV of either endpoint by more than uv_tolerance × max(1, extent of
// the UVs), or when only one of the two has UVs. Boundary edges are never
// seams. Returns sorted edge ids.
std::vector<int> seam_edges_from_uv(const Mesh& mesh, double uv_tolerance = 1e-5);

// Traces the seam subgraph into chains.
//
// Junction rule: at a vertex with two seam edges the walk goes on. At a
// vertex with three or more, incident edges are paired greedily by the most
// opposite directions (smallest cosine first; ties broken by the
// lexicographic position order of the far endpoints), and only pairs at more
// than 90° are paired; unpaired edges end their chain there. Each maximal
// walk is then split where it revisits a vertex, so every closed piece is a
// simple loop. A loop starts at, and an open chain is read from, the choice
// of start and direction whose sequence of vertex positions is
// lexicographically smallest.
std::vector<Chain> trace_chains(const Mesh& mesh, const std::vector<int>& seam_edges);

namespace detail {
// The junction rule of trace_chains on its own: unit directions of the k
// seam ends at one vertex and their far endpoints' positions; returns the
// paired ends (indices into dir). Ties after the cosine and the far
// positions go to the smaller index pair.
std::vector<std::pair<int, int>> pair_junction_ends(const std::vector<Vec3>& dir, const std::vector<Vec3>& far);
}  // namespace detail

// Algorithm 2 of the paper. Patches start as the mesh's connected
// components. Repeatedly: take the largest patch by 3D area (ties within
// 1e-9 relative: the patch whose lexicographically smallest vertex position
// is smaller); among the loops that lie inside it (both triangles of every
// loop edge in the patch) and split it into exactly two pieces, take the one
// with the best balance min(A1,A2)/max(A1,A2) (ties within 1e-9: the longer
// loop, then the smaller position sequence); cut; a patch without such a
// loop is retired. Loops never chosen (they do not split their patch, e.g. a
// ring around a torus, or touch several patches) follow, then open chains;
// both groups by decreasing 3D length (ties: more edges, then the smaller
// position sequence).
std::vector<Chain> canonical_order(const Mesh& mesh, std::vector<Chain> chains);

// trace_chains + canonical_order.
std::vector<Chain> chaining_seams(const Mesh& mesh, const std::vector<int>& seam_edges);

std::vector<int> tokens_from_chains(const std::vector<Chain>& chains);

// Checks a token sequence against the grammar and the decoder's masks: ends
// with one [EOS]; no control token at a chain start; every chain has an edge;
// each step is a mesh edge; no immediate backtrack (A-B-A); no undirected
// edge twice. Returns "" when valid, else what is wrong.
std::string validate_tokens(const Mesh& mesh, const std::vector<int>& tokens);

// The undirected edges a set of chains covers (sorted edge ids); throws
// Error(kInvalidArgument) on a step that is not a mesh edge.
std::vector<int> chain_edges(const Mesh& mesh, const std::vector<Chain>& chains);

}  // namespace seamgen
