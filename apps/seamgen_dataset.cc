// `seamgen-dataset --manifest M.jsonl --out DIR`: training samples from
// artist-UV'd meshes, with the same mesh core and seam code as inference.
// A developer tool beside the `seamgen` binary (trainer/data/build_dataset.py
// runs it); it uses the engine's internals, which `seamgen` does not.
//
// Writes DIR/samples-NNNNN.jsonl (one sample per line, schema in
// trainer/data/README.md) and DIR/stats.json (per source: parts seen, kept,
// dropped by each filter, duplicates, unreadable files). The whole folder is
// built beside DIR and renamed into place, so a failed run leaves the old one.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "seams/dataset.h"
#include "base/error.h"

namespace seamgen::dataset_tool {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string manifest, out;
  DatasetOptions opt;
  int jobs = 0;
  size_t shard_size = 1000;
  bool quiet = false;
};

struct Entry {
  json meta;
  std::string obj;
  // results
  std::vector<std::string> lines;     // one JSON sample per part kept
  std::vector<uint64_t> hashes;
  DatasetCounts counts;
  std::string error;
};

json vec3s(const std::vector<Vec3>& v) {
  json a = json::array();
  for (const auto& p : v) a.push_back({float(p[0]), float(p[1]), float(p[2])});
  return a;
}

void process(Entry& e, const DatasetOptions& opt) {
  try {
    const InputMesh in = load_mesh(e.obj);
    const Mesh mesh = build_mesh(in, BuildOptions{}, nullptr);
    std::vector<PartSample> parts = dataset_parts(mesh, opt, e.counts);
    int idx = 0;
    for (PartSample& s : parts) {
      json j;
      j["id"] = e.meta.value("source", "") + ":" + e.meta.value("source_file", e.obj) + "#" + std::to_string(idx++);
      j["source"] = e.meta.value("source", "");
      j["source_file"] = e.meta.value("source_file", "");
      j["family"] = e.meta.value("family", "");
      j["split"] = e.meta.value("split", "train");
      if (e.meta.contains("role")) j["role"] = e.meta["role"];
      j["positions"] = vec3s(s.positions);
      j["normals"] = vec3s(s.normals);
      j["faces"] = s.part.tris;
      j["ring_offsets"] = s.part.ring_offsets;
      j["ring"] = s.part.ring;
      j["tokens"] = s.tokens;
      j["n_chains"] = s.n_chains;
      j["n_loops"] = s.n_loops;
      j["n_seam_edges"] = s.n_seam_edges;
      j["n_uv_islands"] = s.n_islands;
      j["n_triangles"] = s.part.num_tris();
      e.lines.push_back(j.dump());
      e.hashes.push_back(s.geometry_hash);
    }
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream o(p, std::ios::binary);
  o << text;
  if (!o) throw Error(ErrorCode::kIo, p.string() + ": write failed");
}

void run_dataset(const Args& a) {
  std::ifstream mf(a.manifest);
  if (!mf) throw Error(ErrorCode::kIo, a.manifest + ": cannot open manifest");
  const fs::path base = fs::path(a.manifest).parent_path();
  std::vector<Entry> entries;
  std::string line;
  size_t lineno = 0;
  while (std::getline(mf, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    Entry e;
    try {
      e.meta = json::parse(line);
    } catch (const std::exception&) {
      throw Error(ErrorCode::kFormat, a.manifest + ": line " + std::to_string(lineno) + ": not JSON");
    }
    if (!e.meta.contains("obj") || !e.meta["obj"].is_string())
      throw Error(ErrorCode::kFormat, a.manifest + ": line " + std::to_string(lineno) + ": no \"obj\" path");
    const fs::path obj = e.meta["obj"].get<std::string>();
    e.obj = (obj.is_absolute() ? obj : base / obj).string();
    entries.push_back(std::move(e));
  }
  if (entries.empty()) throw Error(ErrorCode::kInvalidArgument, a.manifest + ": no meshes listed");

  std::unique_ptr<tbb::global_control> limit;
  if (a.jobs > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.jobs);
  std::atomic<size_t> done{0};
  std::mutex log;
  tbb::parallel_for(size_t(0), entries.size(), [&](size_t i) {
    process(entries[i], a.opt);
    const size_t d = ++done;
    if (!a.quiet && (d % 500 == 0 || d == entries.size())) {
      std::lock_guard<std::mutex> g(log);
      std::cerr << "seamgen-dataset: " << d << "/" << entries.size() << " meshes\n";
    }
  });

  // Sequential, in manifest order: dedupe by geometry, shard, count.
  const fs::path out(a.out);
  const fs::path tmp = out.string() + ".tmp";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec) && ec) throw Error(ErrorCode::kIo, tmp.string() + ": cannot create (" + ec.message() + ")");
  std::unordered_set<uint64_t> seen;
  json stats = json::object();
  std::string shard;
  size_t in_shard = 0, shard_no = 0, total = 0;
  auto flush = [&] {
    if (!in_shard) return;
    char name[32];
    std::snprintf(name, sizeof name, "samples-%05zu.jsonl", shard_no++);
    write_file(tmp / name, shard);
    shard.clear();
    in_shard = 0;
  };
  for (Entry& e : entries) {
    const std::string src = e.meta.value("source", "unknown");
    json& s = stats[src];
    if (s.is_null()) {
      s = {{"meshes", 0}, {"unreadable", 0}, {"parts", 0}, {"kept", 0}, {"duplicates", 0},
           {"train", 0}, {"val", 0}, {"dropped", json::object()}};
      for (const auto& f : dataset_filters()) s["dropped"][f] = 0;
    }
    s["meshes"] = s["meshes"].get<size_t>() + 1;
    if (!e.error.empty()) {
      s["unreadable"] = s["unreadable"].get<size_t>() + 1;
      if (!a.quiet) std::cerr << "seamgen-dataset: skipped " << e.error << "\n";
      continue;
    }
    s["parts"] = s["parts"].get<size_t>() + e.counts.parts;
    for (const auto& [k, v] : e.counts.dropped) s["dropped"][k] = s["dropped"][k].get<size_t>() + v;
    const std::string split = e.meta.value("split", "train");
    for (size_t i = 0; i < e.lines.size(); ++i) {
      if (!seen.insert(e.hashes[i]).second) {
        s["duplicates"] = s["duplicates"].get<size_t>() + 1;
        continue;
      }
      s["kept"] = s["kept"].get<size_t>() + 1;
      s[split] = s[split].get<size_t>() + 1;
      shard += e.lines[i];
      shard += '\n';
      ++total;
      if (++in_shard == a.shard_size) flush();
    }
    e.lines.clear();
  }
  flush();
  json meta = {{"samples", total},
               {"shards", shard_no},
               {"options",
                {{"min_triangles", a.opt.min_triangles},
                 {"max_triangles", a.opt.max_triangles},
                 {"max_tokens", a.opt.max_tokens},
                 {"min_uv_area", a.opt.min_uv_area},
                 {"max_zero_uv_share", a.opt.max_zero_uv_share},
                 {"max_islands_per_triangle", a.opt.max_islands_per_triangle},
                 {"density_factor", a.opt.density_factor},
                 {"min_density_share", a.opt.min_density_share},
                 {"too_long", "dropped, not truncated"}}},
               {"filters", dataset_filters()},
               {"sources", stats}};
  write_file(tmp / "stats.json", meta.dump(2) + "\n");
  fs::remove_all(out, ec);
  fs::rename(tmp, out, ec);
  if (ec) throw Error(ErrorCode::kIo, out.string() + ": cannot move the dataset into place (" + ec.message() + ")");
  if (!a.quiet) std::cerr << "seamgen-dataset: " << total << " samples in " << shard_no << " shards -> " << a.out << "\n";
}

}  // namespace

}  // namespace seamgen::dataset_tool

int main(int argc, char** argv) {
  using seamgen::dataset_tool::Args;
  CLI::App app{"seamgen-dataset: build training samples (parts, seams, token sequences) from UV'd meshes"};
  Args a;
  app.add_option("--manifest", a.manifest, "JSON lines: {\"obj\": path (relative to the manifest), \"source\", \"source_file\", \"family\", \"split\"}")->required();
  app.add_option("--out", a.out, "Output folder (replaced when the build succeeds)")->required();
  app.add_option("--min-triangles", a.opt.min_triangles, "Drop parts with fewer triangles")->capture_default_str();
  app.add_option("--max-triangles", a.opt.max_triangles, "Drop parts with more triangles")->capture_default_str();
  app.add_option("--max-tokens", a.opt.max_tokens, "Drop parts whose sequence is longer (T_max)")->capture_default_str();
  app.add_option("--shard-size", a.shard_size, "Samples per shard file")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("-j,--jobs", a.jobs, "Worker threads (0 = all cores)")->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "No progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    seamgen::dataset_tool::run_dataset(a);
  } catch (const std::exception& e) {
    std::cerr << "seamgen-dataset: error: " << e.what() << '\n';
    return 1;
  } catch (...) {
    std::cerr << "seamgen-dataset: error: unknown failure\n";
    return 1;
  }
  return 0;
}
