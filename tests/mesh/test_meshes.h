// Meshes built inside the tests: shapes with a known seam layout, UVs made
// from that layout, and small writers for OBJ / PLY / OFF / STL.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mesh/mesh.h"

namespace seamgen::testing {

struct Shape {
  std::vector<Vec3> positions;
  std::vector<std::array<int, 3>> tris;          // counter-clockwise from outside
  std::set<std::pair<int, int>> seams;           // (a, b) with a < b
  // Loops the construction names, each as the vertex ring it follows.
  std::vector<std::vector<int>> named_loops;
};

void add_seam(Shape& s, int a, int b);

// Unit cube, 12 triangles, cut along the 7 edges of a Latin-cross net.
Shape cube_cross();
// Closed cylinder (y up): side bands between rings y0 < y1 < y2, cone caps;
// seams: the three rings and one vertical line across the side.
Shape cylinder_loop_cut(int segments = 12);
// A long capsule (rings every 0.5 from y=0 to 12, cone caps) with loop cuts
// at y = 6, 3, 9, 1.5, 10.5 (named_loops in that order = canonical order).
Shape capsule_character(int segments = 12);
// Torus with one meridian and one equator (outer) loop crossing at a vertex.
Shape torus_two_loops(int major = 16, int minor = 8);

// Per-corner UVs from the seam set: a corner's UV is a planar projection of
// its position offset by its wedge (the fan sector between seams around its
// vertex), so exactly the seam edges of chains with two or more edges get
// different UVs on their two sides.
// With split_vertices, every (position, UV) pair becomes its own input
// vertex, as exporters write them.
InputMesh with_uvs(const Shape& s, bool split_vertices = false);
InputMesh without_uvs(const Shape& s);

// capsule_character() with an artist-style layout written as an exporter
// would (vertices split per UV): the two ends (cap plus the band up to the
// first loop) as polar discs, the four bands between loops cylindrically
// unrolled and opened by one vertical seam, all packed into [0,1]².
InputMesh capsule_uv_layout(int segments = 12);

// Appends b to a (a multi-part mesh), moving b by `offset`.
void append(InputMesh& a, const InputMesh& b, const Vec3& offset);

void write_obj(const std::string& path, const InputMesh& m);  // v, vt, f v/vt
void write_ply(const std::string& path, const InputMesh& m);  // ascii, no UVs
void write_off(const std::string& path, const InputMesh& m);
void write_stl(const std::string& path, const InputMesh& m);  // binary

// A temporary folder for the test's files (removed at exit).
std::string temp_dir();

}  // namespace seamgen::testing
