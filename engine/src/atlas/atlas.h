// seamgen — from seams to a valid UV atlas.
//
//   Mesh + seam edges ──cut──► charts (triangles joined across non-seam edges;
//                              a vertex gets one copy per chart wedge)
//     ──make_disk──► every chart a topological disk (fewest extra cuts,
//                    preferring concave, sharp and short edges: a
//                    tree-cotree cut graph; a closed sphere-like chart is
//                    opened along a path between two far vertices). A chart
//                    with several boundary loops keeps its holes only when it
//                    flattens well as it is (a panel with a window); else its
//                    boundaries are joined (a tube).
//     ──flatten──► LSCM (two far boundary vertices pinned); Tutte (circle
//                  boundary) where LSCM flips; then ARAP local/global steps
//                  with a line search that keeps every signed UV area > 0.
//                  Charts whose area stretch stays above max_stretch, or
//                  whose flattening overlaps itself, are split in two through
//                  the middle and flattened again
//     ──pack──► one texel density for all charts, packed into [0,1]² with a
//               margin, no overlap: boxes at each chart's minimal-area and
//               most square rotation, skyline-packed in four orders; and a
//               packing by shape (charts rasterised on a 128² grid, four
//               quarter turns each) where that allows a larger scale
//     ──float32──► every UV rounded to a float32 value (what an OBJ reader
//                  parsing the printed digits as float gets back); a sliver
//                  that rounding would flatten or flip (a nearly collinear
//                  3D triangle) has its vertices moved a few float steps
//                  until each triangle keeps a height of 4 float steps
//                  (2^-24) over its longest edge
//
// build_atlas always returns a valid atlas (every triangle mapped, no flipped
// or degenerate UV triangle, no overlap), checked on the float32 values it
// returns, so the OBJ written from it is valid as read back; or it throws
// Error(kInternal).
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

struct AtlasOptions {
  // Gap between charts and to the border, in units of the [0,1]² square.
  // Default 0.005 (about 5 texels at 1024²). 0 = charts may touch.
  double margin = 0.005;
  // Area stretch of a triangle: s = (A_uv / A_3d) / (chart A_uv / chart A_3d)
  // (σ1·σ2 normalised by the chart's own scale); its stretch is max(s, 1/s).
  // A chart whose max stretch over its triangles stays above this after
  // flattening is split further. Default 2 (texel density within 2×). Values ≤ 1 split down to
  // single triangles where needed; use a large value to never split for
  // stretch (flips and overlaps are always split).
  double max_stretch = 2.0;
  // Iterations of the distortion-lowering step (ARAP) after LSCM. Default
  // 20; 0 = LSCM (or Tutte) only, still flip-free.
  int flatten_iterations = 20;
  // Keep the holes of a chart with several boundary loops when it flattens
  // well as it is. Default true; false always joins the boundaries by cuts.
  bool keep_holes = true;
  // Allow 90° rotation of charts while packing, and a chart's most square
  // box (a long strip tilted towards the diagonal) besides its smallest one.
  // Default true; false keeps every chart in the orientation of its
  // smallest box, its sides along u and v.
  bool rotate_charts = true;
  // The user's constraints (Mesh edge ids, any order; default empty).
  // keep_edges: seams whose slit is never closed up (see closed_slit_edges),
  // so each kept seam that is cut stays a seam. forbid_edges: never cut by
  // the repairs below, unless a chart cannot become a flattenable disk
  // without them (a handle or a closed surface that is forbidden all over,
  // a chart that flips or overlaps itself when whole); those are listed in
  // AtlasReport::forced_edges. A chart that would be split for stretch
  // alone across forbidden edges is kept whole instead.
  std::vector<int> keep_edges;
  std::vector<int> forbid_edges;
  // Seam clean-up before flattening: a chart whose 3D compactness
  // (4 pi area / perimeter^2) is below merge_slivers is joined to the
  // neighbour it shares the longest seam run with (kept seams are never
  // removed), when the union is still a disk whose integrated |Gaussian
  // curvature| (sum of |angle deficit| over its interior vertices) is at
  // most pi; smallest first, in passes, until none is left. The flattening
  // below splits the union again if it stretches too much. Default 0 = off;
  // 0.1 takes the slivers and combs of the paper's metric.
  double merge_slivers = 0;
  // The same clean-up for charts of at most merge_tiny triangles (lone
  // triangles and pairs that the seams cut out of a surface: confetti in the
  // layout), joined under the same conditions. Default 1 (lone triangles);
  // 0 = off. A part that is a single small piece has no neighbour and stays.
  int merge_tiny = 1;
  // One fixed texel density for every asset: UV units ([0,1]) per unit of
  // mesh length (e.g. texels per unit / texture size). The charts are
  // packed as for the default and then drawn at this scale instead of the
  // largest that fits; a scale above that largest one is an error
  // (kInvalidArgument: the charts need a larger texture). Default 0 = the
  // largest scale that fits.
  double uv_scale = 0;
  // Splits for packing: when charts that span nearly the whole square bound the
  // packing's scale (long strips leave a band of it empty), each is split in
  // two across its length, through creases where it can, in up to
  // pack_splits rounds; a round is kept only when its halves are disks
  // that flatten within the stretch bound, it cuts no forbidden edge, and
  // the UV area grows by 10% per added chart. Not with uv_scale. Default 0 = off.
  int pack_splits = 0;
  // Bent strips laid out straight: a flattened chart that is a long strip
  // (four corners, ends at least 4× shorter than its sides) bent into an
  // arc or a chevron, filling under 0.9 of its convex hull, is laid out on a
  // rectangle instead (corners held, the boundary sliding along the
  // rectangle's sides, ARAP inside), as an artist straightens a trim or a
  // strap; kept when nothing flips, the stretch bound holds and the mean
  // conformal distortion σ1/σ2 stays at most 1.25. Default true.
  bool straighten_strips = true;
};

struct AtlasReport {
  int charts = 0;                 // in the result
  int input_seam_edges = 0;
  int added_disk_edges = 0;       // cut to make closed or handled charts disks
  int added_boundary_edges = 0;   // cut to join the boundaries of tubes etc.
  int added_stretch_edges = 0;    // cut to split charts that would not flatten well
  int split_charts = 0;           // splits made (each adds one chart)
  int tutte_fallbacks = 0;        // charts whose LSCM flipped and that started from Tutte
  std::vector<std::string> notes; // one line per repair, e.g. "chart 3: closed, 4 edges cut"
  double max_area_stretch = 0;    // over all triangles, after flattening
  double mean_area_stretch = 0;   // 3D-area-weighted mean over all triangles
  double utilisation = 0;         // UV area of all charts / area of [0,1]²
  // UVs are rounded to float32 (what an OBJ reader gets back): triangles
  // too thin for that (a nearly collinear 3D triangle) and the vertices moved
  // on the float grid to repair them.
  size_t float_slivers = 0;
  size_t float_moved_vertices = 0;
  // Seam edges inside a chart whose slit the flattener left closed (both
  // sides within 1e-4 at both ends): their sides were made one, so they are
  // not in Atlas::seam_edges and no written file shows them as seams.
  size_t closed_slit_edges = 0;
  // The gap kept between charts: AtlasOptions::margin, or less where that
  // many charts could not fit with it (halved until they do; a note says so).
  double margin_used = 0;
  // Forbidden edges (AtlasOptions::forbid_edges) cut anyway, sorted, and
  // charts kept whole, over the stretch bound, to spare forbidden edges.
  std::vector<int> forced_edges;
  int stretched_for_forbidden = 0;
  // AtlasOptions::merge_slivers: charts joined to a neighbour, and the
  // input seam edges that removed.
  int merged_slivers = 0;
  int merged_tiny = 0;  // AtlasOptions::merge_tiny (not counted in merged_slivers)
  int removed_seam_edges = 0;  // by both clean-ups
  int straightened_strips = 0;  // charts of the result laid out straight (straighten_strips)
  // UV units per unit of mesh length of the result (AtlasOptions::uv_scale,
  // or the largest that fits), and that largest one.
  double uv_scale = 0;
  double max_uv_scale = 0;
  // AtlasOptions::pack_splits: charts split for packing, and the edges cut.
  int pack_split_charts = 0;
  int added_pack_edges = 0;
};

struct Atlas {
  std::vector<std::array<Vec2, 3>> tri_uv;  // per Mesh triangle corner, in [0,1]²
  std::vector<int> tri_chart;               // chart id per triangle
  // Final seams (sorted Mesh edge ids): every interior edge whose two
  // triangles do not share both endpoint UVs — the input seams that open
  // (a lone seam edge whose both ends are inside one chart closes up and is
  // not listed, nor is a slit the flattener left closed) plus the added cuts.
  std::vector<int> seam_edges;
  int num_charts = 0;
};

Atlas build_atlas(const Mesh& mesh, const std::vector<int>& seam_edges, const AtlasOptions& opt,
                  AtlasReport* report);

// What check_atlas found. Counts are of triangles, overlaps of triangle pairs
// whose UV interiors intersect (pairs in one chart included: a chart whose
// boundary crosses itself).
struct AtlasCheck {
  size_t wrong_size = 0;    // tri_uv / tri_chart do not have one entry per triangle
  size_t non_finite = 0;    // a UV is NaN or infinite
  size_t outside = 0;       // a corner outside [0,1]² (tolerance 1e-9)
  size_t flipped = 0;       // signed UV area < 0
  size_t degenerate = 0;    // |signed UV area| ≤ min_area
  size_t overlaps = 0;      // overlapping pairs found (counting stops at max_overlaps)
  std::string first_problem;  // "" when valid, else a line naming a triangle
  bool valid() const {
    return !wrong_size && !non_finite && !outside && !flipped && !degenerate && !overlaps;
  }
};

// Validity of any per-corner UV layout of `mesh` (ours, an artist's, another
// tool's): flipped or zero-area UV triangles, corners outside [0,1]², and
// overlaps between and within charts (uniform-grid prefilter, then an exact
// separating-axis test that lets triangles touch along edges and corners).
// min_area: UV triangles with |area| at or below it count as degenerate
// (default 1e-14, below what a float UV can resolve).
AtlasCheck check_atlas(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                       double min_area = 1e-14, size_t max_overlaps = 16);
inline AtlasCheck check_atlas(const Mesh& mesh, const Atlas& atlas, double min_area = 1e-14) {
  AtlasCheck c = check_atlas(mesh, atlas.tri_uv, min_area);
  if (atlas.tri_chart.size() != mesh.num_tris()) ++c.wrong_size;
  return c;
}

}  // namespace seamgen
