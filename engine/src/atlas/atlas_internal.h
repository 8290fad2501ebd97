// seamgen — private pieces of the atlas pipeline (atlas_*.cc).
#pragma once

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "atlas/atlas.h"
#include "atlas/uv_overlap.h"
#include "mesh/mesh.h"

namespace seamgen::atlas_detail {

inline Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm3(const Vec3& a) { return std::sqrt(dot3(a, a)); }
inline double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
// Twice the signed area of a UV triangle (> 0 counter-clockwise).
inline double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// One chart as its own manifold triangle mesh: a vertex per wedge (the fan
// of a mesh vertex's corners joined across uncut edges inside the chart).
struct ChartMesh {
  std::vector<int> tri_global;             // mesh triangle per chart triangle
  std::vector<std::array<int, 3>> tris;    // chart vertex ids, mesh winding
  std::vector<Vec3> pos;                   // per chart vertex
  std::vector<int> vert_global;            // mesh vertex per chart vertex
  std::vector<std::array<int, 2>> edges;   // chart vertex pairs (a < b)
  std::vector<std::array<int, 2>> edge_tris;  // second -1 on the boundary
  std::vector<int> edge_global;            // mesh edge per chart edge
  std::vector<std::array<int, 3>> tri_edges;  // edge of corners (k, k+1)
  std::vector<std::vector<int>> boundary_loops;  // vertex cycles, along the winding
  std::vector<uint8_t> on_boundary;        // per vertex
  int genus = 0;

  size_t nv() const { return pos.size(); }
  size_t nt() const { return tris.size(); }
  bool closed() const { return boundary_loops.empty(); }
  bool is_disk() const { return genus == 0 && boundary_loops.size() == 1; }
};

// The chart of the given mesh triangles (joined across edges with cut[e] == 0).
ChartMesh build_chart(const Mesh& mesh, const std::vector<uint8_t>& cut,
                      const std::vector<int>& tris);

// Mesh triangles split into charts: connected across uncut edges.
std::vector<std::vector<int>> charts_from_cuts(const Mesh& mesh, const std::vector<uint8_t>& cut);

// Cut weight of each chart edge: its length, lowered for sharp (high
// dihedral) and concave edges, so cuts prefer them; a forbidden edge
// (forbid[mesh edge], when given) weighs kForbiddenWeight times more.
constexpr double kForbiddenWeight = 1e6;
std::vector<double> cut_weights(const ChartMesh& c, const std::vector<uint8_t>* forbid = nullptr);

// Chart edges to cut so the chart becomes a disk (tree-cotree cut graph:
// shortest-path tree from the boundary, greedy dual spanning tree, one loop
// per leftover edge). Handles (2g loops) and joins between boundaries (b-1
// paths) are cut together; a closed genus-0 chart is opened by a path
// between two far vertices. Returns chart edge ids.
// With forbid (per mesh edge), forbidden edges are cut only where no other
// cut opens the chart.
std::vector<int> disk_cut(const ChartMesh& c, const std::vector<uint8_t>* forbid = nullptr);

// Splits a chart in two through the middle: triangles nearer (along the
// dual graph) to one of two far-apart triangles than to the other, where a
// step across an edge costs the centroid distance over the edge's
// cut_weights factor (length-free), so the fronts slow down at sharp and
// concave edges and the split runs along creases rather than across flat
// panels; the cut is the cheapest by cut_weights among thresholds on the
// difference of the two distances over the middle third of its range, the
// bisector on ties. Returns the two lists of mesh triangles.
std::pair<std::vector<int>, std::vector<int>> split_chart(const ChartMesh& c);

// A chart of at least two triangles cut straight across its length in UV
// (uv: its flattened vertex positions): the triangles whose centroids lie
// below a threshold along the layout's principal axis, and the others; the
// threshold is the one in the middle third whose cut is cheapest by
// cut_weights (a crease there), the middle itself on ties. Either side may
// come out in several pieces (the caller checks).
std::pair<std::vector<int>, std::vector<int>> split_across(const ChartMesh& c, const std::vector<Vec2>& uv);

// The 3D area of chart triangle t.
double tri_area3(const ChartMesh& c, int t);

// Per-triangle 2D coordinates in its own plane: q0 = (0,0), q1 = (|e1|, 0), q2.
std::vector<std::array<Vec2, 3>> local_frames(const ChartMesh& c);

// Least-squares conformal map; pins two far boundary vertices. Returns false
// if the solve fails.
bool lscm(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames,
          std::vector<Vec2>& uv);
// Tutte embedding with the (single) boundary loop on a circle by arc length.
bool tutte(const ChartMesh& c, std::vector<Vec2>& uv);
// The interior vertices of uv placed at the mean of their neighbours, the
// boundary's as given (an embedding when the boundary is convex).
bool tutte_interior(const ChartMesh& c, std::vector<Vec2>& uv);
// ARAP local/global iterations; the line search keeps every signed area
// above a floor (never flips). uv must start flip-free. fixed (per vertex,
// per coordinate u, v; nonzero = held where it is) defaults to vertex 0.
void arap(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames, int iterations,
          std::vector<Vec2>& uv, const std::vector<std::array<uint8_t, 2>>* fixed = nullptr);

// A bent strip laid out straight (AtlasOptions::straighten_strips): uv is a
// flattened disk chart; when its outline has exactly four corners (turning
// ≥ kStripCorner, every other boundary vertex less) that split it into two
// long sides and two ends at least kStripAspect times shorter, and it fills
// less than kStripConvexity of its convex hull, the chart is laid out on a
// rectangle (the mean side length by the mean end length, boundary by 3D
// arc length, interior by Tutte), then relaxed by ARAP with the corners
// held, the sides' vertices sliding along the long edges and the ends'
// along the short ones. Kept (uv replaced, true) when no triangle flips,
// the area stretch stays within max_stretch and the mean conformal
// distortion (σ1/σ2, 3D-area weighted) at most kStripConformal. Else, for
// a strip cut across at a slant, the same on the parallelogram its ends
// make (each end's run along and across the side before it, as flattened;
// the ends held), under the same bounds.
constexpr double kStripCorner = M_PI / 4;
constexpr double kStripAspect = 4;
constexpr double kStripConvexity = 0.9;
constexpr double kStripConformal = 1.25;
bool straighten_strip(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames, int iterations,
                      double max_stretch, std::vector<Vec2>& uv);
// The chart's UV area over its convex hull's (the hull of its boundary
// loops: of a flip-free chart, the hull of all its UVs); 0 when either is
// not positive.
double hull_fill(const ChartMesh& c, const std::vector<Vec2>& uv);
// Mean conformal distortion σ1/σ2 of the map, weighted by 3D area.
double mean_conformal(const ChartMesh& c, const std::vector<std::array<Vec2, 3>>& frames,
                      const std::vector<Vec2>& uv);

// Scales uv so the chart's UV area equals its 3D area.
void normalise_scale(const ChartMesh& c, std::vector<Vec2>& uv);
size_t count_non_positive(const ChartMesh& c, const std::vector<Vec2>& uv, double rel_eps);
// Max and area-weighted sum of the per-triangle area stretch (see AtlasOptions).
struct Stretch {
  double max = 1, weighted_sum = 0, area = 0;
};
Stretch area_stretch(const ChartMesh& c, const std::vector<Vec2>& uv);

// The atlas as written: every UV is a float32 value (what an OBJ reader
// parsing the printed digits as float gets back), and every triangle keeps,
// on those values, twice its signed UV area above
//   floor = max(kFloatMinArea2, kFloatMinHeight · longest UV edge),
// i.e. a height of 4 float steps (2^-24 each, the spacing of floats in
// [0.5, 1)) over its longest edge and an area far above the zero-area
// threshold of `seamgen eval` (1e-12 · UV diagonal²). A sliver that is
// valid in double but not after rounding (a nearly collinear 3D triangle)
// has its vertices moved on the float grid: each vertex of a failing
// triangle takes the nearby float position (9×9 offsets of 2^k steps,
// k = 0..14) that best raises the worst slack of the triangles around it.
// Pairs of triangles that rounding made overlap (a boundary that nearly
// touches itself) are then pushed apart the same way.
constexpr double kFloatMinHeight = 4.0 / (1 << 24);
constexpr double kFloatMinArea2 = 1e-11;
double float_area2_floor(const Vec2& a, const Vec2& b, const Vec2& c);
struct FloatRepair {
  size_t bad_before = 0;      // triangles under the floor right after rounding
  size_t bad_after = 0;       // after the moves (0 = all good)
  size_t overlaps_before = 0; // overlapping pairs within the chart after rounding
  size_t moved_vertices = 0;
};
// Rounds uv (in [0,1]², clamped) to float32 and repairs (see above).
FloatRepair quantise_to_float(const std::vector<std::array<int, 3>>& tris, std::vector<Vec2>& uv);

// Convex hull (counter-clockwise, no collinear points).
std::vector<Vec2> convex_hull(std::vector<Vec2> pts);
// Rotation angle that makes the hull's bounding box smallest in area.
double min_area_rotation(const std::vector<Vec2>& hull);
// Rotations worth packing: the min-area box's, then (when it differs) the
// one whose box has the smallest longer side (the most square box).
std::vector<double> candidate_rotations(const std::vector<Vec2>& hull);

// Packs rectangles into [0,1]², each given as one or more options (w, h)
// (its boxes at the candidate rotations): returns the uniform scale s and,
// per rectangle, its lower-left corner, the option used and whether it is
// turned by 90°; the scaled rectangles keep `margin` from each other and
// the border. Skyline bottom-left, four orders tried (shorter side, area,
// longer side, perimeter, all descending), a binary search of s per order;
// the largest s wins.
struct Placement {
  double x = 0, y = 0;
  bool turned = false;
  int option = 0;
  int quarter = -1;  // pack_bitmap: quarter turns (0..3) counter-clockwise; -1: `turned` says
};
double pack_rectangles(const std::vector<std::vector<Vec2>>& sizes, double margin, bool allow_turn,
                       std::vector<Placement>& out);
// Packing by shape: charts (their UV triangles, each chart's box corner at
// the origin, box sizes[i]) rasterised on a grid of cells² (128, 256 or 512)
// over [m/2, 1 − m/2] (cells within m/2 of a chart, so charts on disjoint
// cells keep m apart and m off the border), largest first, each at the
// lowest then leftmost free position over its four quarter turns (two when
// !allow_turn). A binary search of `iterations` halvings looks for a common
// scale above 1.01·s_lo (the rectangle packer's), up to the scale that would
// fill the square or, when max_gain > 0, max_gain·s_lo; returns it, or 0
// when none fits.
double pack_bitmap(const std::vector<std::vector<std::array<Vec2, 3>>>& charts, const std::vector<Vec2>& sizes,
                   double s_lo, double margin, bool allow_turn, std::vector<Placement>& out, int cells = 128,
                   double max_gain = 0, int iterations = 7);

}  // namespace seamgen::atlas_detail
