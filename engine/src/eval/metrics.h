// seamgen — UV quality metrics (MeshTailor §4 and supplement "Metric
// Details"), for any UV'd Mesh: ours, an artist's, another tool's.
//
// Every metric is computed on the welded Mesh (build_mesh) with its
// per-corner UVs (Mesh::tri_uv / tri_has_uv). Charts (UV islands) are
// triangles joined across interior edges whose two sides agree on both UVs
// (the seam rule of seam_edges_from_uv, same tolerance). Triangles without
// UVs belong to no chart and are left out of every metric but the count.
//
// Normalisation: before anything is measured the mesh is scaled uniformly so
// that the longest side of its bounding box spans [-1, 1] (length 2). The UVs
// are used as given (their scale cancels in every ratio below).
//
// Distortion (as PartUV's evaluation code computes it)
//   R      = Σ A_uv / Σ A_3d over the triangles with UVs;
//   d_f    = (A_uv,f / A_3d,f) / R;  d_f = max(d_f, 1/d_f) (∞ for A_uv = 0);
//            d_f = min(d_f, 10);
//   faces with A_3d,f < mean(A_3d) / 10⁴ are skipped;
//   distortion = mean of d_f over the remaining faces (1 = area preserving up
//   to one global scale; higher is worse).
//   angle_preservation = 1 − median_f |cos θ_f|, θ_f the angle between the
//   tangents ∂P/∂u and ∂P/∂v of face f (P = 3D position as a function of the
//   UV); faces with zero UV area are skipped. 1 = conformal everywhere.
//
// Islands (UV space, one value per chart, reported as the mean over charts)
//   compactness = 4π · area / perimeter²  (1 for a disc, π/4 for a square);
//                 perimeter = total UV length of all its boundary loops.
//   convexity   = area / area(convex hull of its UVs)  (1 = convex).
//   rectangularity = area / area(smallest rectangle around its UVs).
//   area = Σ |signed UV area| of its triangles.
//   comb: a chart thinner than compactness kCombCompactness that is no
//   straight strip (rectangularity under kStripRectangularity): a comb, a
//   bent or curved strip, or a sliver triangle. A straight strip (a trim, a
//   strap laid out as a long rectangle) is thin but fine to paint on.
//   comb_share = comb charts / charts.
//
// Seams
//   seam_length_per_area      = L / A  (the paper's "seam length / 3D area"),
//   seam_length_per_sqrt_area = L / √A (scale-free),
//   L = total 3D length of the seam edges, A = total 3D surface area, both
//   after the [-1,1] scaling.
//   jaggedness: every UV boundary loop of every chart is resampled at
//   kJaggedSamples points spaced uniformly in arc length; at each sample i
//   the paper's discrete curvature κ_i = ‖p_{i−1} − 2p_i + p_{i+1}‖ is divided
//   by the step h = perimeter / kJaggedSamples: where both chords have length
//   h this is 2·sin(θ_i/2), θ_i the turning angle there (≈ θ_i in radians,
//   so the value does not depend on the UV scale). jaggedness = mean of
//   κ_i/h over all samples of all loops. A convex smooth loop turns 2π in
//   total, i.e. ≈ 2π/kJaggedSamples ≈ 0.098 per sample; zig-zags add to it.
//   boundary_turning = mean over loops of Σ_i θ_i / 2π on the same samples
//   (1 for any convex loop, larger for wiggly ones).
//
// Validity
//   faces_without_uv : triangles with a corner lacking a UV;
//   zero_area_uv     : triangles with |A_uv| ≤ 1e-12 · (UV bbox diagonal)²;
//   flipped          : non-zero UV area whose sign disagrees with the
//                      majority (by UV area) orientation of their chart;
//   overlap pairs    : pairs of non-degenerate UV triangles whose interiors
//                      overlap, by the atlas check's definition
//                      (atlas/uv_overlap.h: by more than 1e-9 × the larger
//                      side of the UV bounding box), split into within one chart and
//                      across charts; overlap_area = Σ over those pairs of the
//                      intersection area / total UV area. Counting stops at
//                      kMaxOverlapPairs pairs (a layout of stacked copies);
//   non_disk_charts  : charts that are not a topological disk, i.e. whose
//                      Euler characteristic V − E + F ≠ 1 or that have other
//                      than exactly one boundary loop (a band has χ = 0 and
//                      two loops, a closed chart no loop).
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "seams/seams.h"

namespace seamgen {

constexpr int kJaggedSamples = 64;  // samples per UV boundary loop
constexpr double kCombCompactness = 0.1;
constexpr double kStripRectangularity = 0.8;
constexpr size_t kMaxOverlapPairs = size_t{1} << 24;  // overlap pairs counted at most

struct MetricsOptions {
  double uv_tolerance = 1e-5;  // as seam_edges_from_uv: UVs closer are equal
  bool overlaps = true;        // the overlap test (the only super-linear part)
};

struct ChartMetrics {
  int triangles = 0;
  double uv_area = 0;
  double area_3d = 0;        // after the [-1,1] scaling
  double perimeter = 0;      // UV
  double compactness = 0;
  double convexity = 0;
  double rectangularity = 0;
  int boundary_loops = 0;
  int euler = 0;             // V − E + F
  bool disk = false;
  bool comb = false;
};

struct UvMetrics {
  int triangles = 0;
  int charts = 0;
  double distortion = 0;
  double angle_preservation = 0;
  double compactness = 0;           // mean over charts
  double convexity = 0;             // mean over charts
  int comb_charts = 0;              // thin and no straight strip (see above)
  double comb_share = 0;            // comb_charts / charts
  double seam_length = 0;           // L (after scaling)
  double surface_area = 0;          // A (after scaling)
  double seam_length_per_area = 0;
  double seam_length_per_sqrt_area = 0;
  double jaggedness = 0;
  double boundary_turning = 0;
  int seam_edges = 0;
  int boundary_loops = 0;
  // Packing: uv_area = sum of |UV area| over the mapped triangles
  // (overlapping ones count twice); utilisation = uv_area / area of [0,1]²
  // (what `seamgen cut --report` calls utilisation, for UVs in the square);
  // utilisation_bbox = uv_area / area of the UVs' bounding box (for layouts
  // in any range, e.g. another tool's).
  double uv_area = 0;
  double utilisation = 0;
  double utilisation_bbox = 0;
  // validity
  int faces_without_uv = 0;
  int zero_area_uv = 0;
  int flipped = 0;
  int overlap_pairs = 0;            // within + across
  int overlap_pairs_within = 0;
  int overlap_pairs_across = 0;
  int overlapping_triangles = 0;    // triangles in at least one pair
  double overlap_area = 0;          // fraction of the total UV area
  int non_disk_charts = 0;
  // A usable atlas: every face mapped, no zero-area or flipped UV triangle,
  // no overlap. Non-disk charts are reported but allowed: a panel with a
  // window may keep its hole when it flattens without overlap (build_atlas
  // keep_holes); a closed or handled chart cannot flatten without flips or
  // overlaps, so those tests catch it.
  bool valid() const { return faces_without_uv == 0 && zero_area_uv == 0 && flipped == 0 && overlap_pairs == 0; }
  std::vector<ChartMetrics> per_chart;
};

// The metrics of mesh.tri_uv (throws Error(kInvalidArgument) if the mesh has
// no UVs at all).
UvMetrics compute_metrics(const Mesh& mesh, const MetricsOptions& opt = {});

// Charts of mesh.tri_uv: chart id per triangle (−1 without UVs), numbered in
// order of their first triangle. Returns the number of charts.
int uv_charts(const Mesh& mesh, std::vector<int>& tri_chart, double uv_tolerance = 1e-5);

// Loop-induced part segmentation (MeshTailor §4.3): the parts the closed
// loops alone cut the surface into, coarse to fine. Parts start as the
// connected components, numbered by decreasing 3D area (ties: the smaller
// lexicographic vertex position). The loops (chains with loop = true) are
// then applied in the given order (give canonical_order's order): a loop
// that splits a part leaves the largest piece (by 3D area) its id and gives
// each other piece the next free id, largest first. Open chains are ignored.
struct PartSegmentation {
  std::vector<int> tri_part;      // per Mesh triangle
  int num_parts = 0;
  // Per part: the index in `chains` of the loop that created it (−1 for a
  // connected component).
  std::vector<int> created_by;
};
PartSegmentation loop_parts(const Mesh& mesh, const std::vector<Chain>& chains);

// Per-triangle values carried to the input's faces: an input face takes the
// value of its first kept triangle; a face build_mesh dropped takes the most
// common value among the kept triangles at its vertices (input_to_vertex),
// or −1 if none.
std::vector<int> input_face_values(const InputMesh& in, const Mesh& mesh, const std::vector<int>& tri_value);

}  // namespace seamgen
