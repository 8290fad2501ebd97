// seamgen — from seams to a valid UV atlas.
//
//   Mesh + seam edges ──cut──► charts (triangles joined across non-seam edges)
//     ──make_disk──► every chart a topological disk (fewest extra cuts,
//                    preferring concave, hidden and sharp edges)
//     ──flatten──► LSCM start, then a flip-free step lowering area distortion;
//                  charts whose stretch stays high are split further
//     ──pack──► each chart rotated to its minimal bounding box, one texel
//               density for all, packed into [0,1]² with a margin, no overlap
//
// build_atlas always returns a valid atlas (every triangle mapped, no flipped
// or degenerate UV triangle, no overlap) or throws Error(kInternal).
#pragma once

#include <string>
#include <vector>

#include "seamgen/mesh.h"

namespace seamgen {

struct AtlasOptions {
  // Gap between charts and to the border, in units of the [0,1]² square.
  // Default 0.005 (about 5 texels at 1024²). 0 = charts may touch.
  double margin = 0.005;
  // A chart whose area stretch (max over its triangles of
  // max(σ1/σ2-based area ratio, its inverse) after normalisation) stays
  // above this after flattening is split further. Default 4.
  double max_stretch = 4.0;
  // Iterations of the distortion-lowering step after LSCM. Default 20;
  // 0 = LSCM only (still flip-free: flipped charts are split).
  int flatten_iterations = 20;
};

struct AtlasReport {
  int charts = 0;                 // in the result
  int input_seam_edges = 0;
  int added_disk_edges = 0;       // cut to make closed or handled charts disks
  int added_boundary_edges = 0;   // cut to join the boundaries of tubes etc.
  int added_stretch_edges = 0;    // cut to split charts that would not flatten well
  std::vector<std::string> notes; // one line per repair, e.g. "chart 3: closed, 4 edges cut"
  double max_area_stretch = 0;    // over all triangles, after flattening
};

struct Atlas {
  std::vector<std::array<Vec2, 3>> tri_uv;  // per Mesh triangle corner, in [0,1]²
  std::vector<int> tri_chart;               // chart id per triangle
  std::vector<int> seam_edges;              // final seams: input + added (sorted Mesh edge ids)
  int num_charts = 0;
};

Atlas build_atlas(const Mesh& mesh, const std::vector<int>& seam_edges, const AtlasOptions& opt,
                  AtlasReport* report);

}  // namespace seamgen
