// seamgen — the mesh core shared by inference and dataset building.
//
// Data flow:  file ──load_mesh──► InputMesh (the file's own vertex and face
// ids) ──build_mesh──► Mesh: welded by position, degenerate and duplicate
// faces dropped, triangulated, consistently oriented and manifold (every edge
// has one or two faces, every vertex one fan). Every Mesh vertex and triangle
// keeps a link back to the InputMesh, so results can always be reported in the
// input's own 0-based ids. No input face is dropped without being counted in
// RepairReport.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace seamgen {

using Vec3 = std::array<double, 3>;
using Vec2 = std::array<double, 2>;

// A polygon soup exactly as the file holds it.
struct InputMesh {
  std::string path;                    // where it came from ("" for arrays)
  std::vector<Vec3> positions;         // file order = input vertex ids
  std::vector<uint32_t> face_offsets;  // face f = corners [off[f], off[f+1])
  std::vector<int64_t> corner_vertex;  // vertex id per corner (unvalidated)
  std::vector<Vec2> corner_uv;         // per corner, valid where corner_has_uv
  std::vector<uint8_t> corner_has_uv;
  bool has_uv = false;                 // any corner has a UV
  size_t reader_skipped_faces = 0;     // face records with < 3 distinct vertices the
                                       // reader could not hand over (counted as degenerate)

  size_t num_faces() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
  size_t face_size(size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
  // Appends a face; uvs may be empty (no UVs) or hold one UV per corner.
  void add_face(const std::vector<int64_t>& verts, const std::vector<Vec2>& uvs = {});
};

// Reads OBJ (with per-corner vt), PLY (with per-vertex texcoords), OFF and STL
// into a soup (io/mesh_io.cc): nothing is merged or dropped here beyond STL's
// equal corners and OBJ records with fewer than three distinct vertices.
// Throws Error naming the file on a missing/unsupported/unreadable file or a
// file without faces.
InputMesh load_mesh(const std::string& path);
// The file name's extension, lower case, with its dot (".stl"; "" if none):
// how load_mesh picks the reader.
std::string lower_ext(const std::string& path);

struct BuildOptions {
  // Vertices closer than weld_tolerance × (bounding-box diagonal) are merged.
  // 0 merges only exactly equal positions.
  double weld_tolerance = 1e-6;
  // Faces whose area is below (area_tolerance × diagonal)² are degenerate.
  double area_tolerance = 1e-7;
};

// What build_mesh changed, so no repair is silent.
struct RepairReport {
  size_t input_vertices = 0;
  size_t input_faces = 0;
  size_t unreferenced_vertices = 0;  // input vertices used by no face
  size_t welded_vertices = 0;        // referenced input vertices merged into others
  size_t polygons_triangulated = 0;  // input faces with more than 3 corners
  size_t degenerate_faces = 0;       // triangles with a repeated vertex or ~zero area
  size_t duplicate_faces = 0;        // same vertices and winding as an earlier one
  size_t double_sided_faces = 0;     // same vertices, reversed winding (back face)
  size_t flipped_faces = 0;          // re-wound to agree with their neighbours
  size_t nonmanifold_edges = 0;      // edges that had more than two faces
  size_t split_vertices = 0;         // vertex copies made to separate fans
  size_t detached_faces = 0;         // faces given their own vertices (last resort)
  size_t triangles = 0;              // triangles in the result
  bool changed_topology() const {
    return flipped_faces || nonmanifold_edges || split_vertices || detached_faces;
  }
  std::string summary() const;       // one line, e.g. for the CLI
};

// A manifold, consistently oriented triangle mesh with links to its input.
struct Mesh {
  std::vector<Vec3> positions;
  std::vector<std::array<int, 3>> tris;        // counter-clockwise corners
  std::vector<int> vertex_input;               // representative (lowest) input vertex id
  std::vector<int> tri_input_face;             // input face this triangle came from
  std::vector<std::array<uint32_t, 3>> tri_input_corner;  // InputMesh corner per triangle corner
  std::vector<int> input_to_vertex;            // per input vertex: a mesh vertex at its
                                               // position (-1 if unused or all its faces dropped;
                                               // empty in extracted components)
  std::vector<std::array<Vec2, 3>> tri_uv;     // per corner (if has_uv)
  std::vector<uint8_t> tri_has_uv;             // all three corners have UVs
  bool has_uv = false;

  // Connectivity, built by build_connectivity() (build_mesh calls it).
  std::vector<std::array<int, 2>> edges;       // (a, b) with a < b, sorted
  std::vector<std::array<int, 2>> edge_tris;   // one or two triangles; -1 if none
  std::vector<std::array<int, 3>> tri_edges;   // edge of corners (k, k+1)
  std::vector<int> ring_offsets;               // CSR 1-ring, see one_ring()
  std::vector<int> ring;

  size_t num_vertices() const { return positions.size(); }
  size_t num_tris() const { return tris.size(); }
  bool is_boundary_edge(int e) const { return edge_tris[e][1] < 0; }
  int find_edge(int a, int b) const;           // edge id or -1
  // The triangle across edge e from triangle t (-1 on the boundary).
  int other_tri(int e, int t) const { return edge_tris[e][0] == t ? edge_tris[e][1] : edge_tris[e][0]; }
  // Corner index (0..2) of vertex v in triangle t, or -1.
  int corner_of(int t, int v) const {
    for (int k = 0; k < 3; ++k)
      if (tris[t][k] == v) return k;
    return -1;
  }
};

// Weld, clean, triangulate, orient and make manifold. Throws Error on
// out-of-range indices, non-finite coordinates or when no face survives.
Mesh build_mesh(const InputMesh& in, const BuildOptions& opt, RepairReport* report);

// Builds edges, edge_tris, tri_edges and the 1-ring table of a Mesh whose
// tris are manifold and oriented (throws Error(kInternal) if not).
//
// 1-ring order: the neighbours of v are listed counter-clockwise around v
// (following the triangles' winding), so consecutive neighbours n_i, n_{i+1}
// span the triangle (v, n_i, n_{i+1}). A boundary vertex starts at the
// neighbour across its leading boundary edge; an interior vertex starts at
// the neighbour with the lexicographically smallest (x, y, z) position. The
// order depends on geometry only, never on vertex ids.
void build_connectivity(Mesh& mesh);

// Charts: triangles joined across the interior edges with cut[e] == 0
// (cut empty: across every interior edge), label[t] numbered in order of
// their first triangle. Triangles with skip[t] != 0 (skip given) get -1 and
// join nothing. Returns the number of charts. The one chart flood fill of
// the engine (components, UV islands, charts of a seam set).
int label_charts(const Mesh& mesh, const std::vector<uint8_t>& cut, std::vector<int>& label,
                 const std::vector<uint8_t>* skip = nullptr);

// Edge-connected components: comp[t] per triangle, numbered in order of
// their first triangle. Returns the number of components.
int connected_components(const Mesh& mesh, std::vector<int>& comp);

// The sub-mesh of the triangles with comp[t] == c. Vertices are numbered in
// order of first use by its triangles; vertex_input/tri_input_face still link
// to the InputMesh. If local_to_parent is given it receives, per local
// vertex, the vertex id in `mesh`.
Mesh extract_component(const Mesh& mesh, const std::vector<int>& comp, int c,
                       std::vector<int>* local_to_parent = nullptr);

double triangle_area(const Mesh& mesh, int t);
Vec3 triangle_normal(const Mesh& mesh, int t);   // unit (0 vector if degenerate)
// Angle in degrees between the normals of an interior edge's two triangles
// (0 = flat, 90 = a cube's edge, 180 = folded back; 0 when one is
// degenerate, and for a boundary edge): the sharp-edge rule's measure
// (trainer/evaluate.py dihedral_angles).
double dihedral_degrees(const Mesh& mesh, int e);
double surface_area(const Mesh& mesh);
// Area-weighted vertex normals, unit length ((0,0,1) where undefined).
std::vector<Vec3> vertex_normals(const Mesh& mesh);

// Area-weighted uniform surface samples with the normal of the sampled face.
// Deterministic for a seed (PCG32, see rng.h).
struct PointSample {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
};
PointSample sample_surface(const Mesh& mesh, size_t count, uint64_t seed);

// Lexicographic (x, y, z) order of positions, the geometric tie-break used
// wherever an order must not depend on vertex ids.
inline bool position_less(const Vec3& a, const Vec3& b) {
  if (a[0] != b[0]) return a[0] < b[0];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[2] < b[2];
}

}  // namespace seamgen
