// xatlas_driver IN.obj OUT.obj [--resolution R] [--padding P] [--brute-force]:
// the whole-process counterpart of `seamgen cut IN.obj -o OUT.obj` for
// bench/vs_xatlas_native.sh and bench/packing_vs_xatlas.py. Reads the OBJ's
// `v` and `f` lines (polygons fanned; the parts bench/export_val_obj.py
// writes are triangles), runs xatlas (AddMesh, Generate: charts,
// parameterisation, packing) with its default options or the pack options
// given, and writes v / vt / f with the UVs scaled into [0,1]², aspect kept
// (divided by the atlas's longer side: without --resolution xatlas's atlas
// is a rectangle of any aspect; with it, an R × R square). Prints
// "atlases N" on stderr when the charts did not fit one atlas. Built outside
// the repository against xatlas's own two source files (xatlas.h,
// xatlas.cpp), which are not part of seamgen.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "xatlas.h"

int main(int argc, char** argv) {
  xatlas::PackOptions pack;
  bool usage = argc < 3;
  for (int i = 3; i < argc && !usage; ++i) {
    if (!std::strcmp(argv[i], "--resolution") && i + 1 < argc) pack.resolution = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--padding") && i + 1 < argc) pack.padding = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--brute-force")) pack.bruteForce = true;
    else usage = true;
  }
  if (usage) {
    std::fprintf(stderr, "usage: xatlas_driver IN.obj OUT.obj [--resolution R] [--padding P] [--brute-force]\n");
    return 2;
  }
  FILE* in = std::fopen(argv[1], "rb");
  if (!in) {
    std::fprintf(stderr, "xatlas_driver: cannot open %s\n", argv[1]);
    return 1;
  }
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  char line[4096];
  while (std::fgets(line, sizeof line, in)) {
    if (line[0] == 'v' && line[1] == ' ') {
      float x, y, z;
      if (std::sscanf(line + 2, "%f %f %f", &x, &y, &z) == 3) pos.insert(pos.end(), {x, y, z});
    } else if (line[0] == 'f' && line[1] == ' ') {
      std::vector<long> f;
      for (char* p = line + 2;;) {
        char* end;
        const long v = std::strtol(p, &end, 10);
        if (end == p) break;
        f.push_back(v > 0 ? v - 1 : static_cast<long>(pos.size() / 3) + v);
        p = end;
        while (*p && *p != ' ' && *p != '\t' && *p != '\n') ++p;  // skip /vt/vn
      }
      for (size_t i = 1; i + 1 < f.size(); ++i)
        idx.insert(idx.end(), {static_cast<uint32_t>(f[0]), static_cast<uint32_t>(f[i]), static_cast<uint32_t>(f[i + 1])});
    }
  }
  std::fclose(in);
  xatlas::Atlas* atlas = xatlas::Create();
  xatlas::MeshDecl decl;
  decl.vertexPositionData = pos.data();
  decl.vertexCount = static_cast<uint32_t>(pos.size() / 3);
  decl.vertexPositionStride = 3 * sizeof(float);
  decl.indexData = idx.data();
  decl.indexCount = static_cast<uint32_t>(idx.size());
  decl.indexFormat = xatlas::IndexFormat::UInt32;
  if (xatlas::AddMesh(atlas, decl) != xatlas::AddMeshError::Success) {
    std::fprintf(stderr, "xatlas_driver: AddMesh failed on %s\n", argv[1]);
    return 1;
  }
  xatlas::Generate(atlas, xatlas::ChartOptions(), pack);
  if (atlas->atlasCount > 1) std::fprintf(stderr, "atlases %u\n", atlas->atlasCount);
  FILE* out = std::fopen(argv[2], "wb");
  if (!out) return 1;
  const xatlas::Mesh& m = atlas->meshes[0];
  const float side = static_cast<float>(atlas->width > atlas->height ? atlas->width : atlas->height);
  const float w = side > 0 ? side : 1.0f, h = w;
  for (uint32_t i = 0; i < m.vertexCount; ++i) {
    const float* p = &pos[3 * m.vertexArray[i].xref];
    std::fprintf(out, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
  }
  for (uint32_t i = 0; i < m.vertexCount; ++i)
    std::fprintf(out, "vt %.9g %.9g\n", m.vertexArray[i].uv[0] / w, m.vertexArray[i].uv[1] / h);
  for (uint32_t i = 0; i + 2 < m.indexCount; i += 3) {
    const uint32_t a = m.indexArray[i] + 1, b = m.indexArray[i + 1] + 1, c = m.indexArray[i + 2] + 1;
    std::fprintf(out, "f %u/%u %u/%u %u/%u\n", a, a, b, b, c, c);
  }
  const bool ok = std::fclose(out) == 0;
  xatlas::Destroy(atlas);
  return ok ? 0 : 1;
}
