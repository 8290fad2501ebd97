// seamgen — when two UV triangles overlap: the one definition used by the
// atlas check (build_atlas, validate_atlas) and by the metrics of `eval`.
//
// Two triangles overlap when their interiors do: no edge line of either has
// the other on its far side within tol = 1e-9 × the layout's extent (the
// larger side of the bounding box of all triangles passed in). Triangles
// that only share an edge or a corner, or touch, do not overlap. Either
// winding is accepted.
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen::atlas_detail {

inline constexpr double kOverlapTolerance = 1e-9;  // × the layout's extent

// How far apart two UV triangles are: the largest gap along an edge normal
// of either (separating-axis theorem); <= 0 when their interiors overlap.
double separation(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b);

// The overlapping pairs (i < j) among tris, near-linear also where
// thousands of triangles meet at one point; stops after max_pairs. Returns
// the number found; appends them to *pairs if given.
size_t overlapping_pairs(const std::vector<std::array<Vec2, 3>>& tris, size_t max_pairs,
                         std::vector<std::pair<int, int>>* pairs = nullptr);

}  // namespace seamgen::atlas_detail
