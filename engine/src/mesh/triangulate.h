// triangulate_polygon: a polygon's triangles by its shape, not a fan.
//
// Input: the polygon's corner positions in order (3 or more; corners may be
// collinear or repeated; the polygon may be non-planar). It is projected
// onto its best-fit plane (Newell's normal). A strictly convex polygon is
// fanned from its first corner (the fan is then exact and was the rule
// before, so convex polygons keep their triangles); any other is ear-clipped
// (Eberly, "Triangulation by Ear Clipping"): repeatedly cut off a corner
// whose triangle turns the polygon's way and contains no other corner,
// preferring the ear with the best shape. Polygons above kMaxEarClipCorners
// corners are fanned (this ear clipping is cubic in the worst case).
// Output: n - 2 triangles as corner indices (0-based, into the input), each
// in the polygon's winding. For a simple polygon they cover it without
// overlap; a self-intersecting or fully degenerate one still gets n - 2
// triangles (some may be degenerate; build_mesh drops those).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen {

inline constexpr size_t kMaxEarClipCorners = 512;

std::vector<std::array<uint32_t, 3>> triangulate_polygon(const std::vector<Vec3>& corners);

}  // namespace seamgen
