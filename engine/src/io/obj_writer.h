// seamgen — writing a mesh back out as OBJ with per-corner UVs.
//
// The output keeps the input's `v` list and face order exactly: input face f
// is written as face f with the same vertex ids, and each corner gets the UV
// of its InputMesh corner through Mesh::tri_input_corner. Polygons stay
// polygons, except one whose triangles the atlas put in different charts or
// gave different UVs at a shared corner (a seam through the polygon): it is
// written as its triangles, in its place, and counted.
//
// Faces build_mesh dropped (degenerate, duplicate) and polygon corners no
// kept triangle covers still get UVs: a corner takes the UV a kept triangle
// has at the same mesh vertex (InputMesh vertex → Mesh::input_to_vertex),
// from the chart most of the face's corners can be found in (the face's own
// chart first). So every face is mapped.
//
// When the input is itself an OBJ file whose faces load_mesh read one for one
// (InputMesh::path), the file is copied line by line — `v`, `vn`, `mtllib`,
// `usemtl`, `o`, `g`, `s`, comments verbatim — with its `vt` lines replaced by
// the new ones (written before the first face) and each `f` line by
// `f v/vt` or `f v/vt/vn` (the corner's own normal index kept). An `f` line
// the reader skipped (fewer than three distinct vertices, "f 5 6 6 5") is
// kept too and mapped like a dropped face. Otherwise (another format, or
// faces that do not line up) the file holds `v` (17 significant digits),
// `vt`, `f v/vt`.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

struct ObjWriteReport {
  size_t faces_written = 0;   // f lines
  size_t uvs = 0;             // distinct vt
  size_t split_polygons = 0;  // polygons written as their triangles
  size_t filled_faces = 0;    // faces with a corner whose UV came from a neighbour
  bool copied_source = false; // the source OBJ's lines were kept
};

// tri_uv and tri_chart are per Mesh triangle (Atlas::tri_uv / tri_chart, or
// Mesh::tri_uv and uv_charts()). Returns the file's text.
std::string obj_with_uvs(const InputMesh& in, const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                         const std::vector<int>& tri_chart, ObjWriteReport* report = nullptr);

}  // namespace seamgen
