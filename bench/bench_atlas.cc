// bench_atlas: build_atlas per part (charts, make_disk, flattening, packing,
// final validity check), one benchmark per part:
//   atlas/fixture/<file>#<part>/<triangles>  the committed fixture meshes
//   atlas/val/<n>/<triangles>                the first validation parts of
//                                            data/dataset (when it exists)
// Seams are the artist's: from the UVs (fixture) or the token chains
// (dataset: token v + 2 is vertex v, 0 = [EOC], 1 = [EOS]).
//
//   build-atlas/bench/bench_atlas [--val_parts=N] [--benchmark_filter=...]
//
// For reference, xatlas takes 25–85 ms per part of a few hundred triangles
// on the development machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "atlas/atlas.h"
#include "mesh/mesh.h"
#include "seams/seams.h"

using namespace seamgen;

namespace {

struct Part {
  std::string name;
  Mesh mesh;
  std::vector<int> seams;
};

std::vector<std::shared_ptr<Part>> fixture_parts(const std::string& dir) {
  std::vector<std::shared_ptr<Part>> out;
  if (!std::filesystem::exists(dir)) return out;
  std::vector<std::filesystem::path> files;
  for (const auto& f : std::filesystem::directory_iterator(dir))
    if (f.path().extension() == ".obj") files.push_back(f.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const Mesh mesh = build_mesh(load_mesh(f.string()), BuildOptions{}, nullptr);
    std::vector<int> comp;
    const int nc = connected_components(mesh, comp);
    for (int c = 0; c < nc; ++c) {
      auto p = std::make_shared<Part>();
      p->mesh = extract_component(mesh, comp, c);
      p->seams = seam_edges_from_uv(p->mesh);
      p->name = "atlas/fixture/" + f.filename().string() + "#" + std::to_string(c) + "/" +
                std::to_string(p->mesh.num_tris());
      out.push_back(p);
    }
  }
  return out;
}

std::vector<std::shared_ptr<Part>> val_parts(const std::string& dir, size_t limit) {
  std::vector<std::shared_ptr<Part>> out;
  if (!std::filesystem::exists(dir) || limit == 0) return out;
  std::vector<std::string> files;
  for (const auto& f : std::filesystem::directory_iterator(dir))
    if (f.path().filename().string().rfind("samples-", 0) == 0) files.push_back(f.path().string());
  std::sort(files.begin(), files.end());
  for (const auto& path : files) {
    std::ifstream in(path);
    std::string line;
    while (out.size() < limit && std::getline(in, line)) {
      if (line.find("\"val\"") == std::string::npos) continue;
      const auto j = nlohmann::json::parse(line);
      if (j.value("split", "") != "val") continue;
      InputMesh im;
      for (const auto& p : j["positions"])
        im.positions.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
      for (const auto& f : j["faces"]) im.add_face({f[0].get<int64_t>(), f[1].get<int64_t>(), f[2].get<int64_t>()});
      auto p = std::make_shared<Part>();
      p->mesh = build_mesh(im, BuildOptions{}, nullptr);
      int prev = -1;
      for (int t : j["tokens"].get<std::vector<int>>()) {
        if (t < kVertexToken) {
          prev = -1;
          continue;
        }
        const int v = p->mesh.input_to_vertex[t - kVertexToken];
        if (prev >= 0 && v >= 0) {
          const int e = p->mesh.find_edge(prev, v);
          if (e >= 0) p->seams.push_back(e);
        }
        prev = v;
      }
      std::sort(p->seams.begin(), p->seams.end());
      p->seams.erase(std::unique(p->seams.begin(), p->seams.end()), p->seams.end());
      p->name = "atlas/val/" + std::to_string(out.size()) + "/" + std::to_string(p->mesh.num_tris());
      out.push_back(p);
    }
    if (out.size() >= limit) break;
  }
  return out;
}

void run_part(benchmark::State& state, const std::shared_ptr<Part>& p) {
  AtlasReport rep;
  for (auto _ : state) {
    Atlas a = build_atlas(p->mesh, p->seams, AtlasOptions{}, &rep);
    benchmark::DoNotOptimize(a.tri_uv.data());
  }
  state.counters["tris"] = static_cast<double>(p->mesh.num_tris());
  state.counters["charts"] = rep.charts;
  state.counters["stretch_max"] = rep.max_area_stretch;
  state.counters["util"] = rep.utilisation;
}

}  // namespace

int main(int argc, char** argv) {
  size_t limit = 36;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--val_parts=", 12) == 0)
      limit = std::stoul(argv[i] + 12);
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  const std::string root = SEAMGEN_SOURCE_DIR;
  std::vector<std::shared_ptr<Part>> parts = fixture_parts(root + "/tests/data/fixture");
  for (auto& p : val_parts(root + "/data/dataset", limit)) parts.push_back(p);
  for (const auto& p : parts)
    benchmark::RegisterBenchmark(p->name.c_str(), [p](benchmark::State& s) { run_part(s, p); })
        ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
