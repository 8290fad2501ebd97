// seamgen — training samples from artist-UV'd meshes (`seamgen dataset`).
//
// The same mesh core and seam code as inference: a mesh is split into its
// connected parts; each part passes a chain of filters (each drop is
// counted by name) and becomes a sample: positions normalised to the part's
// box, normals, triangles, 1-ring table and the ChainingSeams token sequence.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "seams/seams.h"

namespace seamgen {

struct DatasetOptions {
  int min_triangles = 20;            // parts with fewer triangles are dropped
  int max_triangles = 2000;          // ... and with more
  size_t max_tokens = 400;           // T_max: longer sequences are dropped (not truncated)
  double min_uv_area = 1e-6;         // total UV area of the part (UV units²)
  double max_zero_uv_share = 0.10;   // share of faces whose UV triangle has ~no area
  double max_islands_per_triangle = 0.2;
  double density_factor = 4.0;       // texel density within ×4 of the typical one ...
  double min_density_share = 0.5;    // ... on at least this share of the 3D area
};

// Filter names, in the order they are applied.
inline const std::vector<std::string>& dataset_filters() {
  static const std::vector<std::string> f = {
      "too_small", "too_large", "nonmanifold", "missing_uv", "closed_no_seam", "open_no_seam",
      "uv_area_tiny", "zero_area_uv_faces", "too_many_islands", "density_spread", "too_long", "invalid_walk"};
  return f;
}

struct PartSample {
  Mesh part;                       // local ids (see extract_component)
  std::vector<Vec3> positions;     // centred on the box, longest side spans [-1, 1]
  std::vector<Vec3> normals;       // area-weighted vertex normals
  std::vector<int> tokens;
  int n_chains = 0, n_loops = 0, n_seam_edges = 0, n_islands = 0;
  uint64_t geometry_hash = 0;      // equal for equal normalised geometry
};

struct DatasetCounts {
  size_t parts = 0;                // parts seen
  size_t kept = 0;
  std::map<std::string, size_t> dropped;
  void add(const DatasetCounts& o);
};

// UV islands: triangles joined across non-seam edges.
int count_uv_islands(const Mesh& mesh, const std::vector<int>& seam_edges);

// All usable parts of a mesh, in component order.
std::vector<PartSample> dataset_parts(const Mesh& mesh, const DatasetOptions& opt, DatasetCounts& counts);

}  // namespace seamgen
