// An asset pipeline's use of seamgen, in a project of its own: an open
// cylinder built in code (its vertex records interleave position and a
// colour, as an engine's vertex buffer would), cut with the embedded model,
// progress and log lines forwarded to the pipeline's own output.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "seamgen/seamgen.h"
#include "seamgen/seamgen_io.h"

namespace {

struct Vertex {
  float position[3];
  uint8_t rgba[4];
};

}  // namespace

int main() {
  // 16 segments × 4 rings: a tube, which needs at least one cut to flatten.
  const int segments = 16, rings = 4;
  std::vector<Vertex> verts;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 6.283185307179586 * s / segments;
      verts.push_back({{static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.5f * r},
                       {255, 255, 255, 255}});
    }
  std::vector<uint16_t> tris;
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint16_t a = r * segments + s, b = r * segments + (s + 1) % segments;
      const uint16_t c = a + segments, d = b + segments;
      tris.insert(tris.end(), {a, b, d, a, d, c});
    }

  seamgen::api::MeshInput in;
  in.positions = verts.data();
  in.position_type = seamgen::api::RealType::kFloat32;
  in.position_stride = sizeof(Vertex);
  in.vertex_count = verts.size();
  in.indices = tris.data();
  in.index_type = seamgen::api::IndexType::kUInt16;
  in.triangle_count = tris.size() / 3;

  seamgen::api::CutOptions opt;
  opt.seed = 7;
  int log_lines = 0;
  double last = -1;
  opt.log = [&](seamgen::api::LogLevel, std::string_view msg) {
    ++log_lines;
    std::printf("log: %.*s\n", static_cast<int>(msg.size()), msg.data());
  };
  opt.progress = [&](seamgen::api::Stage, double pct) {
    last = pct;
    return true;
  };

  seamgen::api::CutResult res;
  if (seamgen::api::Error e = seamgen::api::cut(in, opt, &res)) {
    std::printf("cut failed: %s: %s\n", seamgen::api::status_string(e.status), e.message.c_str());
    return 1;
  }
  std::printf("seamgen %s: %zu triangles -> %d charts, %zu seam edges, valid %d, progress %.0f%%\n",
              seamgen::api::version(), res.triangle_count, res.chart_count, res.seam_edge_count(),
              res.metrics.valid ? 1 : 0, last);
  // The file API (seamgen_io.h) from the same library: a missing file is one
  // error naming it.
  seamgen::api::MeshFile file;
  const seamgen::api::Error missing = seamgen::api::load_mesh_file("no-such-mesh.obj", &file);
  std::printf("missing file: %s: %s\n", seamgen::api::status_string(missing.status), missing.message.c_str());
  const bool ok = res.metrics.valid && res.corner_uvs.size() == 6 * res.triangle_count && res.seam_edge_count() > 0 &&
                  log_lines > 0 && last == 100.0 && missing &&
                  missing.message.find("no-such-mesh.obj") != std::string::npos;
  std::printf("%s\n", ok ? "embed: ok" : "embed: FAILED");
  return ok ? 0 : 1;
}
