// seamgen — glTF 2.0 in and out (.gltf and .glb), through tinygltf.
//
// Reading (GltfAsset::read): the whole asset is kept as tinygltf parsed it;
// every glTF mesh with at least one triangle primitive (TRIANGLES,
// TRIANGLE_STRIP, TRIANGLE_FAN; indexed or not, indices of any unsigned
// component type) becomes one GltfMesh: an InputMesh soup of all its triangle
// primitives, one soup vertex per (primitive, vertex), one face per triangle
// in primitive and index order. Its positions are in the world space of the
// lowest-numbered node that uses the mesh (node transforms respected, so a
// non-uniform scale shapes the seams and the charts), or in mesh space when
// no node uses it or that node is skinned. One atlas is made per glTF mesh,
// so every instance of a mesh shares its UVs. The soup carries the
// primitive's TEXCOORD_0 (or another set, if asked) as corner UVs, with v
// flipped (see below).
// Points and lines primitives are kept in the file but not unwrapped.
//
// Bad files are an Error (kIo / kFormat / kInvalidMesh) naming the file and,
// where tinygltf found it, tinygltf's own message: unreadable JSON, a
// truncated .glb, a missing or undecodable buffer, accessors that point
// outside their buffer, out-of-range indices, a primitive without POSITION.
// Compressed geometry (KHR_draco_mesh_compression, EXT_meshopt_compression)
// is refused. Images are never decoded: their bytes are kept as they are.
//
// Writing (GltfAsset::write): every node, mesh, primitive, material,
// texture, image, sampler, skin, animation, camera, scene, extension and
// extra of the input is kept. In each unwrapped primitive the new UVs go to
// TEXCOORD_<uv_set>: uv_set 0 replaces TEXCOORD_0; uv_set 1 keeps TEXCOORD_0
// as it is and adds TEXCOORD_1 (what lightmap bakers read). A vertex whose
// corners got different UVs (a new seam runs through it) is split: vertex v
// keeps its index for its first UV, each further UV gets a copy appended
// after the primitive's vertices, with every other attribute (and morph
// target) copied byte for byte; indices are rewritten. No vertex is merged or
// dropped, so a primitive's vertex count grows exactly by the splits. Strips
// and fans are written as TRIANGLES with indices; a non-indexed TRIANGLES
// primitive never needs a split and stays non-indexed. All buffer data ends
// up in one buffer: the BIN chunk of a .glb, or a base64 data URI in a .gltf
// (one self-contained file, so the write is atomic); buffer views only the
// replaced accessors used are dropped. External image URIs are written as
// they were (relative to the output's folder).
//
// UV convention: glTF puts the texture origin at the top left, seamgen (like
// OBJ) at the bottom left, so UVs are written as (u, 1 − v) and read back the
// same way: the atlas keeps its orientation (no mirrored charts) in both.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

// True for a path ending in .gltf or .glb (any case).
bool is_gltf_path(const std::string& path);
bool is_glb_path(const std::string& path);

// One glTF mesh as a polygon soup.
struct GltfMesh {
  int mesh = -1;                        // index into the asset's meshes
  std::string name;                     // the glTF mesh's name ("" if none)
  int node = -1;                        // node whose world transform was applied (-1: mesh space)
  int instances = 0;                    // nodes that use this mesh
  InputMesh soup;                       // triangles of all its triangle primitives
  std::vector<int> vertex_primitive;    // per soup vertex: primitive index within the mesh
  std::vector<uint32_t> vertex_index;   // per soup vertex: its vertex index in that primitive
  std::vector<int> face_primitive;      // per soup face: primitive index within the mesh
  std::vector<int> primitive_material;  // per primitive of the glTF mesh: its material (-1 = none)
  int triangle_primitives = 0;          // primitives unwrapped
  int other_primitives = 0;             // points / lines primitives (kept, not unwrapped)
};

struct GltfWriteOptions {
  // TEXCOORD set the new UVs go to. Default 0 (replaces TEXCOORD_0). A set n
  // must not leave a gap: every unwrapped primitive needs TEXCOORD_0 ..
  // TEXCOORD_{n-1} already (glTF requires consecutive sets).
  int uv_set = 0;
  // .glb (true) or .gltf JSON (false). Default false.
  bool binary = false;
  // Prepended to every relative image URI (not data:, not absolute, no
  // scheme), so the images of an asset written into another folder still
  // resolve: the path from the new folder to the asset's own, with '/' and
  // a trailing '/', spaces and '%' percent-encoded. Default "" (URIs as read).
  std::string image_uri_prefix;
};

struct GltfWriteReport {
  size_t primitives_rewritten = 0;  // triangle primitives given new UVs
  size_t vertices_in = 0;           // vertices of those primitives before
  size_t vertices_out = 0;          // ... and after the splits
  size_t split_vertices = 0;        // copies added (vertices_out − vertices_in)
  size_t dropped_buffer_views = 0;  // views only replaced accessors used
  size_t bytes = 0;                 // size of the written file
};

class GltfAsset {
 public:
  // Throws Error naming the file on anything it cannot read (see above).
  // The soups carry TEXCOORD_<uv_set> as their corner UVs (default 0; none
  // where a primitive lacks that set).
  static GltfAsset read(const std::string& path, int uv_set = 0);
  GltfAsset(GltfAsset&&) noexcept;
  GltfAsset& operator=(GltfAsset&&) noexcept;
  ~GltfAsset();

  const std::string& path() const;
  // The glTF meshes with triangle primitives, in glTF mesh order.
  const std::vector<GltfMesh>& meshes() const;
  size_t num_nodes() const;
  size_t num_materials() const;
  size_t num_mesh_slots() const;  // all glTF meshes, with or without triangles

  // The new UVs of meshes()[i]: one per soup corner (InputMesh corner ids),
  // in seamgen's convention (v up). Meshes without new UVs are written as
  // they were. Throws Error(kInvalidArgument) on a wrong count.
  void set_uvs(size_t i, std::vector<Vec2> corner_uv);

  // The file's bytes. Throws Error(kInvalidArgument) when uv_set would leave
  // a gap in some primitive's TEXCOORD sets.
  std::string write(const GltfWriteOptions& options, GltfWriteReport* report = nullptr) const;

 private:
  struct Impl;
  explicit GltfAsset(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Per-corner UVs of `in` from an atlas of `mesh` = build_mesh(in): each kept
// triangle's corner gives its UV to its InputMesh corner; corners of faces
// build_mesh dropped (degenerate, duplicate, back faces) take the UV a kept
// triangle has at the same mesh vertex, from the chart most of the face's
// corners can be found in, so every corner is mapped. `filled` (if given)
// counts the faces that needed this.
std::vector<Vec2> corner_uvs_from_atlas(const InputMesh& in, const Mesh& mesh,
                                        const std::vector<std::array<Vec2, 3>>& tri_uv,
                                        const std::vector<int>& tri_chart, size_t* filled = nullptr);

}  // namespace seamgen
