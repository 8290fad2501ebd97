// engine_runner: the engine side of bench/vs_pytorch.py, without the CLI.
//
//   engine_runner MODEL.sgw [--reps=N] [--threads=T] [--seed=S] [--sampled] [--encoder=f32|bf16]
//                 [--temperature=T] [--samples=K] [--candidates=K] [--keep-sharp=DEG] [--forbid-flat=DEG]
//                 MESH.obj...
//   engine_runner --bandwidth
//
// Per mesh: load + build_mesh (not timed), then generate_seams N times
// (greedy unless --sampled); prints one JSON object per line with the median
// wall / process-CPU / encode / decode milliseconds and the chains in input vertex ids.
// --encoder: ModelOptions::encoder_math (default f32).
// --keep-sharp=DEG: every edge whose faces' normals differ by more than DEG
// degrees is a kept seam (GenerateOptions::keep_edges: decoded first, the
// model continues after them). --forbid-flat=DEG: every interior edge at
// most DEG degrees sharp is forbidden (GenerateOptions::forbid_edges).
// --samples=K (trainer/posttrain.py's sampler; K >= 0): per mesh, the greedy chains
// plus K sampled sequences with seeds S, S+1, ..., S+K-1 at --temperature
// (default 0.1), printed as {"mesh", "greedy": chains, "samples": [chains...]};
// no timing. --candidates=K (implies --sampled): best of K sequences decoded
// side by side (GenerateOptions::candidates), scored by their seam vertex
// count only, so that the timing is the model's (the CLI scores by atlas);
// "decode_rows" is the rows the decoder forwarded (= "steps" for K = 1).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <time.h>

#include <nlohmann/json.hpp>

#include "model/generate.h"
#include "seamgen/kernels/kernels.h"
#include "mesh/mesh.h"
#include "model/model.h"

namespace {
double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Single-core read bandwidth with the engine's own dispatched SIMD dot
// kernel (the loads a decode step's gemv does), per working-set size: the
// buffer is read whole, repeatedly, best of 7 trials of >= 20 ms each.
// Prints one JSON line {"bandwidth": [{"bytes": B, "gb_s": G}, ...]}.
int bandwidth() {
  namespace k = seamgen::kernels;
  nlohmann::json rows = nlohmann::json::array();
  for (size_t bytes : {size_t(32) << 10, size_t(256) << 10, size_t(1) << 20, size_t(2) << 20,
                       size_t(4) << 20, size_t(16) << 20, size_t(256) << 20}) {
    const size_t n = bytes / sizeof(float);
    std::vector<float> a(n, 1.0f), b(n, 0.5f);
    const size_t half = n / 2;  // dot(a[0:h], a[h:n]) reads the buffer once
    volatile float sink = 0;
    double best = 0;
    for (int trial = 0; trial < 7; ++trial) {
      size_t reps = 0;
      const auto t0 = std::chrono::steady_clock::now();
      double dt = 0;
      do {
        sink = sink + k::dot(a.data(), a.data() + half, half);
        ++reps;
        dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } while (dt < 0.02);
      best = std::max(best, double(reps) * double(2 * half * sizeof(float)) / dt / 1e9);
    }
    rows.push_back({{"bytes", bytes}, {"gb_s", best}});
  }
  std::cout << nlohmann::json{{"bandwidth", rows}, {"simd", seamgen::kernels::simd_target()}}.dump()
            << std::endl;
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--bandwidth") == 0) return bandwidth();
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: engine_runner MODEL.sgw [--reps=N] [--threads=T] [--seed=S] [--sampled] "
                 "[--encoder=f32|bf16] [--temperature=T] [--samples=K] [--candidates=K] [--keep-sharp=DEG] [--forbid-flat=DEG] "
                 "MESH...\n");
    return 2;
  }
  int reps = 5;
  int samples = -1;
  seamgen::GenerateOptions opt;
  opt.greedy = true;
  opt.threads = 1;
  std::vector<std::string> meshes;
  seamgen::ModelOptions mo;
  double keep_sharp = 0;   // > 0: edges sharper than this are kept seams (a forced prefix)
  double forbid_flat = -1;  // >= 0: interior edges at most this sharp are forbidden
  for (int i = 2; i < argc; ++i) {
    if (std::strncmp(argv[i], "--reps=", 7) == 0) reps = std::max(1, std::atoi(argv[i] + 7));
    else if (std::strncmp(argv[i], "--threads=", 10) == 0) opt.threads = std::atoi(argv[i] + 10);
    else if (std::strncmp(argv[i], "--seed=", 7) == 0) opt.seed = std::strtoull(argv[i] + 7, nullptr, 10);
    else if (std::strcmp(argv[i], "--sampled") == 0) opt.greedy = false;
    else if (std::strncmp(argv[i], "--temperature=", 14) == 0) opt.temperature = std::atof(argv[i] + 14);
    else if (std::strncmp(argv[i], "--samples=", 10) == 0) samples = std::max(0, std::atoi(argv[i] + 10));
    else if (std::strncmp(argv[i], "--candidates=", 13) == 0) {
      opt.candidates = std::max(1, std::atoi(argv[i] + 13));
      opt.greedy = false;
      opt.score = [](const seamgen::Mesh&, const std::vector<seamgen::Chain>& chains) {
        double n = 0;
        for (const auto& c : chains) n += static_cast<double>(c.verts.size());
        return std::vector<double>{n};
      };
    }
    else if (std::strcmp(argv[i], "--encoder=bf16") == 0) mo.encoder_math = seamgen::EncoderMath::kBF16;
    else if (std::strcmp(argv[i], "--encoder=f32") == 0) mo.encoder_math = seamgen::EncoderMath::kF32;
    else if (std::strncmp(argv[i], "--keep-sharp=", 13) == 0) keep_sharp = std::atof(argv[i] + 13);
    else if (std::strncmp(argv[i], "--forbid-flat=", 14) == 0) forbid_flat = std::atof(argv[i] + 14);
    else meshes.push_back(argv[i]);
  }
  try {
    auto model = seamgen::Model::load(argv[1], mo);
    for (const std::string& path : meshes) {
      const seamgen::Mesh mesh = seamgen::build_mesh(seamgen::load_mesh(path), {}, nullptr);
      opt.keep_edges.clear();
      opt.forbid_edges.clear();
      if (forbid_flat >= 0)
        for (size_t e = 0; e < mesh.edges.size(); ++e)
          if (!mesh.is_boundary_edge(static_cast<int>(e)) &&
              seamgen::dihedral_degrees(mesh, static_cast<int>(e)) <= forbid_flat)
            opt.forbid_edges.push_back(static_cast<int>(e));
      if (keep_sharp > 0)
        for (size_t e = 0; e < mesh.edges.size(); ++e)
          if (seamgen::dihedral_degrees(mesh, static_cast<int>(e)) > keep_sharp) opt.keep_edges.push_back(static_cast<int>(e));
      auto chains_json = [&mesh](const seamgen::GenerateResult& g) {
        nlohmann::json chains = nlohmann::json::array();
        for (const auto& c : g.chains()) {
          nlohmann::json ids = nlohmann::json::array();
          for (int v : c.verts) ids.push_back(mesh.vertex_input[v]);
          chains.push_back(ids);
        }
        return chains;
      };
      if (samples >= 0) {
        seamgen::GenerateOptions o = opt;
        o.greedy = true;
        nlohmann::json out = {{"mesh", path}, {"greedy", chains_json(seamgen::generate_seams(*model, mesh, o))}};
        nlohmann::json drawn = nlohmann::json::array();
        o.greedy = false;
        for (int k = 0; k < samples; ++k) {
          o.seed = opt.seed + uint64_t(k);
          drawn.push_back(chains_json(seamgen::generate_seams(*model, mesh, o)));
        }
        out["samples"] = drawn;
        std::cout << out.dump() << std::endl;
        continue;
      }
      std::vector<double> total, cpu, enc, dec;
      seamgen::GenerateResult r;
      for (int k = 0; k < reps; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_ms();
        r = seamgen::generate_seams(*model, mesh, opt);
        cpu.push_back(cpu_ms() - c0);
        total.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        enc.push_back(r.stats.encode_ms);
        dec.push_back(r.stats.decode_ms);
      }
      const nlohmann::json chains = chains_json(r);
      nlohmann::json out = {{"mesh", path},
                            {"verts", mesh.num_vertices()},
                            {"tris", mesh.num_tris()},
                            {"components", r.stats.components},
                            {"steps", r.stats.steps},
                            {"decode_rows", r.stats.decode_rows},
                            {"candidates", opt.candidates},
                            {"hit_t_max", r.stats.hit_t_max},
                            {"total_ms", median(total)},
                            {"cpu_ms", median(cpu)},
                            {"encode_ms", median(enc)},
                            {"decode_ms", median(dec)},
                            {"threads", r.stats.threads},
                            {"simd", seamgen::kernels::simd_target()},
                            {"chains", chains}};
      std::cout << out.dump() << std::endl;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "engine_runner: %s\n", e.what());
    return 1;
  }
  return 0;
}
