// seamgen — the topology and curvature of a chart: a set of triangles of a
// Mesh joined across some of their edges. Used where charts are joined
// (divided parts' patch boundaries, the atlas's sliver merge) to tell
// whether the union is still a disk and nearly developable.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/union_find.h"

namespace seamgen {

class ChartTopology {
 public:
  explicit ChartTopology(const Mesh& m);
  // (Euler characteristic, integrated |Gaussian curvature|) of `faces` with
  // interior edge e joined where joined(e): vertices are corner wedges joined
  // across the joined edges; the curvature sums |angle deficit| over the
  // vertices inside the chart (every triangle around them in it, every edge
  // around them joined, not on the mesh boundary). A disk has chi = 1.
  std::pair<int, double> eval(const std::vector<int>& faces, const std::function<bool(int)>& joined);

 private:
  const Mesh& m_;
  UnionFind uf_;
  std::vector<int> count_;       // corners per wedge root (scratch, kept zero)
  std::vector<double> deficit_;  // angle deficit per vertex
  std::vector<int> faces_at_;    // triangles per vertex
  std::vector<char> boundary_;   // vertex on the mesh boundary
  std::vector<int> joined_at_;   // joined edges per vertex (scratch, kept zero)
};

}  // namespace seamgen
