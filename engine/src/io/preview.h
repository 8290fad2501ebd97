// seamgen — a preview picture of seams and UVs, for a person to judge at a
// glance.
//
// Left: the mesh from four directions (front, back, side, top; orthographic,
// z-buffered, flat Lambert shading, both sides lit, back faces darker) with
// the UV checker on its surface and each seam chain drawn as a thick line in
// its own colour (outlined in black, depth-tested with a small bias so seams
// on the far side stay hidden). Right: the UV layout — every chart filled
// with the checker in its own pastel tint, flipped triangles in red, chart
// outlines in the colour of the seam chain they come from (mesh borders dark
// grey), and the [0,1]² square framed.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "seams/seams.h"

namespace seamgen {

struct PreviewOptions {
  int panel = 400;          // side of one mesh view in pixels; the UV panel is 2×
  int supersample = 3;      // anti-aliasing: render at this factor, then box-filter
  int checker = 16;         // checker squares across the UV extent
  std::string title;        // printed at the top left ("" = none)
  // The mesh's up axis: 0 = +x, 1 = +y (the default; glTF's), 2 = +z (the
  // convention of many CAD and DCC tools): the views turn it upright.
  int up_axis = 1;
};

// The preview as PNG bytes. tri_uv / tri_chart per Mesh triangle (tri_chart
// may be empty: one chart); chains in the order they should be coloured.
std::string render_preview_png(const Mesh& mesh, const std::vector<std::array<Vec2, 3>>& tri_uv,
                               const std::vector<int>& tri_chart, const std::vector<Chain>& chains,
                               const PreviewOptions& opt = {});

}  // namespace seamgen
