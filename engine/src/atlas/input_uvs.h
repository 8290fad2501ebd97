// seamgen — UVs for the input's faces that the Mesh does not hold: the one
// rule behind CutResult::corner_uvs (api), the OBJ writer's vt and the glTF
// writer's TEXCOORD.
//
// build_mesh drops faces (duplicates, the second side of a double-sided
// face, degenerate ones) and the readers may hand over faces it never sees;
// every input corner still needs a UV. For a face with corners not set by
// its own kept triangles:
//  1. twin: a face of three corners on the three mesh vertices of a kept
//     triangle (a duplicate, or the other side) takes that triangle's chart
//     and, vertex by vertex, its UVs;
//  2. otherwise its chart is its own kept triangles' (own_chart), else the
//     chart most of its corners' vertices belong to (ties: the lowest id),
//     and each unset corner takes the UV that chart has at its vertex (or
//     the vertex's first chart's);
//  3. a corner at a vertex no kept triangle uses takes a set corner's UV of
//     the same face.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

class InputUvFill {
 public:
  // tri_uv / tri_chart: per Mesh triangle (tri_chart may be shorter: chart 0).
  InputUvFill(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv, const std::vector<int>& tri_chart);

  // One face: verts[0..n) its input vertex ids, uv / set its corners (set[i]
  // != 0 where uv[i] is already known). Fills the rest; returns the chart
  // the face was given (-1 if no corner touches a kept triangle).
  int fill(const int64_t* verts, uint32_t n, int own_chart, Vec2* uv, uint8_t* set) const;

 private:
  int mesh_vertex(int64_t v) const;
  const Mesh& m_;
  const std::vector<std::array<Vec2, 3>>& tri_uv_;
  std::vector<int> chart_;                                  // per Mesh triangle
  std::vector<std::vector<std::pair<int, Vec2>>> at_vertex_;  // (chart, uv) per mesh vertex, one per chart
  std::map<std::array<int, 3>, int> by_vertices_;            // sorted mesh vertices -> first kept triangle
};

}  // namespace seamgen
