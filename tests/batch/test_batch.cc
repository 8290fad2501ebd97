// `seamgen batch` end to end: statuses and errors in the log, valid outputs,
// no partial outputs, --resume, --shard, --jobs, lists, exit codes.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../apps/cli_util.h"
#include "../gltf/gltf_fixture.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;

namespace {

const std::string kCubes = std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/fixture/cubes.obj";

const char* const kCube =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
const char* const kTetraOff = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// The input folder: three good meshes (two formats, a subfolder), a broken
// OBJ (face index out of range), an empty PLY, and files batch must ignore.
const fs::path& inputs() {
  static const fs::path in = [] {
    const fs::path d = fs::path(dir()) / "in";
    put(d / "cube.obj", kCube);
    put(d / "sub" / "tetra.off", kTetraOff);
    fs::copy_file(kCubes, d / "sub" / "cubes.obj");
    put(d / "broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    put(d / "empty.ply", "");
    put(d / "notes.txt", "not a mesh\n");
    put(d / ".hidden.obj", kCube);
    return d;
  }();
  return in;
}

const std::set<std::string> kAll = {"broken.obj", "cube.obj", "empty.ply", "sub/cubes.obj", "sub/tetra.off"};
const std::set<std::string> kGood = {"cube.obj", "sub/cubes.obj", "sub/tetra.off"};

std::string stem(const std::string& rel) {
  const fs::path p(rel);
  return (p.parent_path() / p.stem()).generic_string();
}

std::vector<nlohmann::json> read_log(const fs::path& p) {
  std::vector<nlohmann::json> lines;
  std::ifstream f(p);
  std::string line;
  while (std::getline(f, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// path → the log's (last) line for it; every path must appear once.
std::map<std::string, nlohmann::json> by_path(const std::vector<nlohmann::json>& log) {
  std::map<std::string, nlohmann::json> m;
  for (const auto& j : log) {
    INFO(j.dump());
    CHECK(m.count(j["path"].get<std::string>()) == 0);
    m[j["path"].get<std::string>()] = j;
  }
  return m;
}

std::set<std::string> keys(const std::map<std::string, nlohmann::json>& m) {
  std::set<std::string> s;
  for (const auto& [k, v] : m) s.insert(k);
  return s;
}

Run batch(const std::string& out, const std::string& extra = "") {
  return run("batch " + inputs().string() + " --out " + (fs::path(dir()) / out).string() + " --greedy " + extra);
}

// One flat polygon of n corners on a circle: with n = 100,000 its cut
// takes about 25 s and 170 MB on the development machine (the model's seams
// on a fan of 100,000 slivers, then as many charts), far above the limits
// the tests below set, whatever the machine.
std::string big_polygon(int n) {
  std::ostringstream s;
  for (int i = 0; i < n; ++i) s << "v " << std::cos(2 * M_PI * i / n) << " " << std::sin(2 * M_PI * i / n) << " 0\n";
  s << "f";
  for (int i = 1; i <= n; ++i) s << " " << i;
  s << "\n";
  return s.str();
}

// Files under `d` whose names start with '.' (temporaries left behind).
size_t hidden_files(const fs::path& d) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) n += e.path().filename().string()[0] == '.';
  return n;
}


TEST_CASE("batch cuts glTF assets into glTF files of the same container, with the new UVs", "[batch][gltf]") {
  const fs::path in = fs::path(dir()) / "gltf";
  const auto scene = gltf_test::test_scene();
  put(in / "scene.glb", scene.glb());
  put(in / "sub" / "scene.gltf", scene.gltf());
  put(in / "cube.obj", kCube);
  const fs::path out = in / "out";
  const Run r = run("batch " + in.string() + " --out " + out.string() + " --greedy -q");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto log = by_path(read_log(out / "batch.jsonl"));
  CHECK(keys(log) == std::set<std::string>{"cube.obj", "scene.glb", "sub/scene.gltf"});
  for (const char* p : {"scene.glb", "sub/scene.gltf"}) {
    INFO(p);
    CHECK(log.at(p)["status"] == "ok");
    CHECK(log.at(p)["valid"] == true);
    CHECK(!log.at(p)["outputs"].contains("seams"));
  }
  // the outputs open again, keep their container, and the octahedron (no UVs in the input) has TEXCOORD_0
  const auto glb = gltf_test::load((out / "scene.glb").string());
  const auto txt = gltf_test::load((out / "sub" / "scene.gltf").string());
  CHECK(gltf_test::slurp_file((out / "scene.glb").string()).substr(0, 4) == "glTF");
  CHECK(gltf_test::slurp_file((out / "sub" / "scene.gltf").string()).substr(0, 1) == "{");
  for (const auto* f : {&glb, &txt}) {
    CHECK(f->j["meshes"].size() == 3);
    CHECK(f->j["meshes"][1]["primitives"][0]["attributes"].contains("TEXCOORD_0"));
  }
  CHECK(!fs::exists(out / "scene.seams.json"));
  CHECK(fs::exists(out / "scene.report.json"));
  CHECK(fs::exists(out / "cube.seams.json"));  // OBJ inputs keep all three outputs
}

}  // namespace

TEST_CASE("batch: every file gets a status, good outputs are valid, failures leave nothing", "[batch]") {
  const fs::path out = fs::path(dir()) / "all";
  // A stale output of the broken file from an "earlier run": it must not survive the error.
  put(out / "broken.obj", "stale\n");
  const Run r = batch("all", "--jobs 1");
  INFO(r.err);
  CHECK(r.code == 2);  // documented: 2 = finished, some files failed
  const auto log = by_path(read_log(out / "batch.jsonl"));
  CHECK(keys(log) == kAll);
  for (const std::string& p : kGood) {
    INFO(p);
    const auto& j = log.at(p);
    CHECK(j["status"] == "ok");
    CHECK(j["error"].is_null());
    CHECK(j["charts"].get<int>() >= 1);
    CHECK(j["seams"].get<int>() >= 1);
    CHECK(j["valid"] == true);
    CHECK(j["seconds"].get<double>() >= 0);
    const std::string obj = slurp((out / (stem(p) + ".obj")).string());
    CHECK(obj.find("\nvt ") != std::string::npos);
    CHECK(obj.find("\nf ") != std::string::npos);
    const auto rep = nlohmann::json::parse(slurp((out / (stem(p) + ".report.json")).string()));
    CHECK(rep["metrics"]["validity"]["valid"] == true);
    CHECK(rep["atlas"]["charts"] == j["charts"]);
    const auto seams = nlohmann::json::parse(slurp((out / (stem(p) + ".seams.json")).string()));
    CHECK(seams["seam_edges"].size() == j["seams"].get<size_t>());
    CHECK(seams["model"]["greedy"] == true);
  }
  CHECK(log.at("cube.obj")["triangles"] == 12);
  CHECK(log.at("sub/tetra.off")["triangles"] == 4);
  CHECK(log.at("broken.obj")["status"] == "error");
  CHECK(log.at("broken.obj")["error"].get<std::string>().find("broken.obj") != std::string::npos);
  CHECK(log.at("empty.ply")["status"] == "error");
  CHECK(log.at("empty.ply")["error"].get<std::string>().find("empty file") != std::string::npos);
  for (const char* stem : {"broken", "empty"})
    for (const char* ext : {".obj", ".seams.json", ".report.json"}) CHECK_FALSE(fs::exists(out / (stem + std::string(ext))));
  CHECK_FALSE(fs::exists(out / "notes.obj"));
  CHECK_FALSE(fs::exists(out / ".hidden.obj"));
  CHECK(hidden_files(out) == 0);
  // Plain progress lines when stderr is not a terminal, and a summary.
  CHECK(r.err.find("seamgen: batch [5/5] ") != std::string::npos);
  CHECK(r.err.find("3 ok, 2 failed, 0 skipped") != std::string::npos);
}

TEST_CASE("batch --resume skips finished files and redoes failed, changed and re-optioned ones", "[batch][resume]") {
  const fs::path out = fs::path(dir()) / "resume";
  const fs::path in = fs::path(dir()) / "resume-in";
  put(in / "a.obj", kCube);
  put(in / "b.off", kTetraOff);
  put(in / "c.obj", "v 0 0 0\nf 1 1 1\n");
  const std::string cmd = "batch " + in.string() + " --out " + out.string() + " --greedy --jobs 1";
  REQUIRE(run(cmd).code == 2);
  const auto mtime_a = fs::last_write_time(out / "a.obj");
  const std::string bytes_b = slurp((out / "b.obj").string());

  const Run r = run(cmd + " --resume");
  INFO(r.err);
  CHECK(r.code == 2);  // c.obj is tried again and fails again
  auto log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 6);  // appended: the first run's 3 lines + 3 new ones
  std::map<std::string, std::string> second;
  for (size_t i = 3; i < 6; ++i) second[log[i]["path"]] = log[i]["status"];
  CHECK(second == std::map<std::string, std::string>{{"a.obj", "skipped"}, {"b.off", "skipped"}, {"c.obj", "error"}});
  CHECK(fs::last_write_time(out / "a.obj") == mtime_a);

  // A fixed input, a changed input and a missing output are redone; the rest skipped.
  put(in / "c.obj", kCube);
  put(in / "a.obj", std::string(kCube) + "# edited\n");
  fs::remove(out / "b.seams.json");
  REQUIRE(run(cmd + " --resume").code == 0);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 9);
  for (size_t i = 6; i < 9; ++i) CHECK(log[i]["status"] == "ok");
  CHECK(slurp((out / "b.obj").string()) == bytes_b);

  // Everything finished: nothing redone.
  const auto mtime_c = fs::last_write_time(out / "c.obj");
  REQUIRE(run(cmd + " --resume").code == 0);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 12);
  for (size_t i = 9; i < 12; ++i) CHECK(log[i]["status"] == "skipped");
  CHECK(fs::last_write_time(out / "c.obj") == mtime_c);

  // Other cut options: every file redone.
  REQUIRE(run(cmd + " --resume --margin 0.02").code == 0);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 15);
  for (size_t i = 12; i < 15; ++i) CHECK(log[i]["status"] == "ok");

  // Without --resume the log starts afresh and everything is redone.
  REQUIRE(run(cmd).code == 0);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 3);
  for (const auto& j : log) CHECK(j["status"] == "ok");
}

TEST_CASE("batch --shard 1/2 and 2/2 together take every file exactly once, the same every time", "[batch][shard]") {
  const fs::path out = fs::path(dir()) / "shards";
  REQUIRE(batch("shards", "--shard 1/2").code != 1);
  REQUIRE(batch("shards", "--shard 2/2").code != 1);
  const auto s1 = keys(by_path(read_log(out / "batch.shard-1-of-2.jsonl")));
  const auto s2 = keys(by_path(read_log(out / "batch.shard-2-of-2.jsonl")));
  std::set<std::string> both;
  both.insert(s1.begin(), s1.end());
  both.insert(s2.begin(), s2.end());
  CHECK(both == kAll);
  CHECK(s1.size() + s2.size() == kAll.size());
  // Deterministic: a second run of shard 1/2 (elsewhere) takes the same files.
  REQUIRE(batch("shards-again", "--shard 1/2").code != 1);
  CHECK(keys(by_path(read_log(fs::path(dir()) / "shards-again" / "batch.shard-1-of-2.jsonl"))) == s1);
  // --shard 1/1 is everything, logged as batch.jsonl.
  REQUIRE(batch("shards-one", "--shard 1/1").code == 2);
  CHECK(keys(by_path(read_log(fs::path(dir()) / "shards-one" / "batch.jsonl"))) == kAll);
  // N = 3 shards over one output folder (as a job array writes them): every
  // file exactly once, each shard's outputs next to the others'.
  std::set<std::string> three;
  size_t total = 0;
  for (int k = 1; k <= 3; ++k) {
    REQUIRE(batch("shards-three", "--shard " + std::to_string(k) + "/3").code != 1);
    const auto s = keys(by_path(read_log(fs::path(dir()) / "shards-three" /
                                         ("batch.shard-" + std::to_string(k) + "-of-3.jsonl"))));
    three.insert(s.begin(), s.end());
    total += s.size();
  }
  CHECK(three == kAll);
  CHECK(total == kAll.size());
  for (const std::string& good : kGood) CHECK(fs::exists(fs::path(dir()) / "shards-three" / (stem(good) + ".obj")));
  for (const char* bad : {"3/2", "0/2", "1/0", "1-2", "1/2x"}) {
    INFO(bad);
    check_one_line_error(batch("shards-bad", std::string("--shard ") + bad), "--shard");
  }
}

TEST_CASE("batch --jobs 2 writes the same outputs as --jobs 1", "[batch][jobs]") {
  REQUIRE(batch("j1", "--jobs 1").code == 2);
  REQUIRE(batch("j2", "--jobs 2").code == 2);
  const fs::path a = fs::path(dir()) / "j1", b = fs::path(dir()) / "j2";
  const auto la = by_path(read_log(a / "batch.jsonl")), lb = by_path(read_log(b / "batch.jsonl"));
  CHECK(keys(la) == kAll);
  CHECK(keys(lb) == kAll);
  for (const std::string& p : kAll) CHECK(la.at(p)["status"] == lb.at(p)["status"]);
  for (const std::string& p : kGood) {
    INFO(p);
    const std::string oa = slurp((a / (stem(p) + ".obj")).string());
    CHECK_FALSE(oa.empty());
    CHECK(oa == slurp((b / (stem(p) + ".obj")).string()));
    CHECK(slurp((a / (stem(p) + ".seams.json")).string()) == slurp((b / (stem(p) + ".seams.json")).string()));
  }
  CHECK(hidden_files(b) == 0);
}

TEST_CASE("batch over a list file: relative paths, comments, a missing file, exit codes", "[batch][list]") {
  const fs::path lists = fs::path(dir()) / "lists";
  put(lists / "meshes" / "a.obj", kCube);
  put(lists / "meshes" / "a.off", kTetraOff);  // shares the stem "a": both keep their extension
  put(lists / "list.txt", "# meshes to unwrap\nmeshes/a.obj\n\n  meshes/a.off  \nmeshes/missing.obj\nmeshes/a.obj\n");
  const fs::path out = fs::path(dir()) / "list-out";
  const Run r = run("batch " + (lists / "list.txt").string() + " --out " + out.string() + " --greedy -q");
  INFO(r.err);
  CHECK(r.code == 2);
  const auto log = by_path(read_log(out / "batch.jsonl"));  // a.obj listed twice, run once
  CHECK(keys(log) == std::set<std::string>{"meshes/a.obj", "meshes/a.off", "meshes/missing.obj"});
  CHECK(log.at("meshes/missing.obj")["error"].get<std::string>().find("no such file") != std::string::npos);
  CHECK(fs::exists(out / "meshes" / "a.obj.obj"));
  CHECK(fs::exists(out / "meshes" / "a.off.obj"));
  CHECK(fs::exists(out / "meshes" / "a.off.report.json"));
  // -q: only the summary, because a file failed.
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find("2 ok, 1 failed") != std::string::npos);

  // All ok: exit 0.
  put(lists / "good.txt", (lists / "meshes" / "a.obj").string() + "\n");
  CHECK(run("batch " + (lists / "good.txt").string() + " --out " + (fs::path(dir()) / "good-out").string() +
            " --greedy -q")
            .code == 0);
  // No inputs at all, or no such input: the batch cannot run (exit 1).
  fs::create_directories(lists / "nothing");
  check_one_line_error(run("batch " + (lists / "nothing").string() + " --out " + out.string()), "no mesh files");
  check_one_line_error(run("batch " + (lists / "nope").string() + " --out " + out.string()), "no such file");
  const Run h = run("batch --help");
  CHECK(h.code == 0);
  for (const char* opt : {"--out", "--jobs", "--shard", "--resume", "--weights", "--seed", "--greedy", "--margin"})
    CHECK(h.out.find(opt) != std::string::npos);
}

TEST_CASE("batch: a file over --file-timeout is stopped in its worker, the others go on", "[batch][limits]") {
  // A 100,000-corner polygon takes far longer than the 3 s allowed; the
  // cube next to it takes a fraction of a second.
  const fs::path in = fs::path(dir()) / "slow_in";
  put(in / "fan.obj", big_polygon(100000));
  put(in / "cube.obj", kCube);
  const fs::path out = fs::path(dir()) / "slow_out";
  const auto t0 = std::chrono::steady_clock::now();
  const Run r = run("batch " + in.string() + " --out " + out.string() + " --greedy -q --file-timeout 3 --jobs 1");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(secs < 60);
  const auto log = by_path(read_log(out / "batch.jsonl"));
  REQUIRE(keys(log) == std::set<std::string>{"cube.obj", "fan.obj"});
  CHECK(log.at("cube.obj")["status"] == "ok");
  CHECK(log.at("fan.obj")["status"] == "error");
  CHECK(log.at("fan.obj")["error"].get<std::string>().find("fan.obj: stopped after the time limit of 3 s") !=
        std::string::npos);
  CHECK(log.at("fan.obj")["seconds"].get<double>() < 30);
  for (const char* ext : {".obj", ".seams.json", ".report.json"}) {
    CHECK(fs::exists(out / ("cube" + std::string(ext))));
    CHECK_FALSE(fs::exists(out / ("fan" + std::string(ext))));
  }
  CHECK(hidden_files(out) == 0);
}

TEST_CASE("batch: worker processes write what the batch process writes", "[batch][limits]") {
  // The default (a worker per file, limits on) and --file-timeout 0
  // --file-memory 0 (inside the batch process) give byte-identical outputs.
  const Run a = batch("iso_on", "--jobs 2");
  const Run b = batch("iso_off", "--jobs 2 --file-timeout 0 --file-memory 0");
  CHECK(a.code == 2);
  CHECK(b.code == 2);
  const auto la = by_path(read_log(fs::path(dir()) / "iso_on" / "batch.jsonl"));
  const auto lb = by_path(read_log(fs::path(dir()) / "iso_off" / "batch.jsonl"));
  REQUIRE(keys(la) == kAll);
  REQUIRE(keys(lb) == kAll);
  for (const std::string& p : kAll) {
    INFO(p);
    CHECK(la.at(p)["status"] == lb.at(p)["status"]);
    CHECK(la.at(p)["error"] == lb.at(p)["error"]);
    for (const char* k : {"triangles", "charts", "seams", "valid", "distortion"}) CHECK(la.at(p).value(k, nlohmann::json()) == lb.at(p).value(k, nlohmann::json()));
  }
  for (const std::string& p : kGood) {
    CHECK(slurp((fs::path(dir()) / "iso_on" / (stem(p) + ".obj")).string()) ==
          slurp((fs::path(dir()) / "iso_off" / (stem(p) + ".obj")).string()));
    CHECK(slurp((fs::path(dir()) / "iso_on" / (stem(p) + ".seams.json")).string()) ==
          slurp((fs::path(dir()) / "iso_off" / (stem(p) + ".seams.json")).string()));
  }
}

#if !defined(__SANITIZE_ADDRESS__)  // no address-space limit under AddressSanitizer
TEST_CASE("batch: a file over --file-memory is logged as out of memory, the batch goes on", "[batch][limits]") {
  // The 100,000-corner polygon needs far more than 100 MiB; the small files
  // beside it fit.
  const fs::path in = fs::path(dir()) / "mem_in";
  put(in / "big.obj", big_polygon(100000));
  put(in / "cube.obj", kCube);
  const fs::path out = fs::path(dir()) / "mem";
  const Run r = run("batch " + in.string() + " --out " + out.string() + " --greedy -q --jobs 1 --file-memory 100");
  INFO(r.err);
  CHECK(r.code == 2);
  const auto log = by_path(read_log(out / "batch.jsonl"));
  REQUIRE(keys(log) == std::set<std::string>{"big.obj", "cube.obj"});
  CHECK(log.at("cube.obj")["status"] == "ok");
  CHECK(log.at("big.obj")["status"] == "error");
  const std::string e = log.at("big.obj")["error"].get<std::string>();
  CHECK(e.find("big.obj: ran out of memory (limit 100 MiB, --file-memory)") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "big.obj"));
  CHECK(fs::exists(out / "cube.obj"));
  // Too little for the model itself: every good file of the shared set
  // fails, named, with the reason (which of the three depends on how far the
  // worker gets: the binary alone maps about 21 MB).
  const Run m = batch("mem_model", "--jobs 1 --file-memory 18");
  CHECK(m.code == 2);
  const auto lm = by_path(read_log(fs::path(dir()) / "mem_model" / "batch.jsonl"));
  REQUIRE(keys(lm) == kAll);
  for (const std::string& p : kGood) {
    INFO(p);
    CHECK(lm.at(p)["status"] == "error");
    const std::string em = lm.at(p)["error"].get<std::string>();
    CHECK((em.find("ran out of memory (limit 18 MiB, --file-memory)") != std::string::npos ||
           em.find("could not start (is --file-memory 18 MiB too small?)") != std::string::npos ||
           em.find("perhaps out of memory under --file-memory 18 MiB") != std::string::npos));
    CHECK(em.find(fs::path(p).filename().string()) != std::string::npos);
  }
  CHECK(hidden_files(out) == 0);
  // Too little even to start the worker (it cannot load, or dies loading):
  // logged with the limit named, and the batch still finishes.
  const Run t = batch("mem_tiny", "--jobs 1 --file-memory 4");
  CHECK(t.code == 2);
  const auto lt = by_path(read_log(fs::path(dir()) / "mem_tiny" / "batch.jsonl"));
  REQUIRE(keys(lt) == kAll);
  CHECK(lt.at("cube.obj")["error"].get<std::string>().find("--file-memory 4 MiB") != std::string::npos);
}
#endif

TEST_CASE("batch does not descend into its own output folder", "[batch]") {
  const fs::path in = fs::path(dir()) / "self";
  put(in / "a.obj", kCube);
  REQUIRE(run("batch " + in.string() + " --out " + (in / "out").string() + " --greedy -q").code == 0);
  REQUIRE(run("batch " + in.string() + " --out " + (in / "out").string() + " --greedy -q").code == 0);
  const auto log = read_log(in / "out" / "batch.jsonl");
  REQUIRE(log.size() == 1);
  CHECK(log[0]["path"] == "a.obj");
}

TEST_CASE("batch --keep-sharp keeps every file's hard edges, and re-options --resume", "[batch][constraints]") {
  const fs::path out = fs::path(dir()) / "sharp";
  const fs::path in = fs::path(dir()) / "sharp-in";
  put(in / "cube.obj", kCube);
  const std::string cmd = "batch " + in.string() + " --out " + out.string() + " --greedy --jobs 1";
  REQUIRE(run(cmd + " --keep-sharp 45").code == 0);
  const nlohmann::json rep = nlohmann::json::parse(slurp((out / "cube.report.json").string()));
  CHECK(rep["constraints"]["kept_edges"] == 12);  // the cube's 12 edges, not its face diagonals
  CHECK(rep["atlas"]["charts"] == 6);
  const nlohmann::json seams = nlohmann::json::parse(slurp((out / "cube.seams.json").string()));
  CHECK(seams["seam_edges"].size() == 12);
  // Another angle is another option set: --resume redoes the file.
  REQUIRE(run(cmd + " --keep-sharp 45 --resume").code == 0);
  auto log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 2);
  CHECK(log[1]["status"] == "skipped");
  REQUIRE(run(cmd + " --keep-sharp 100 --resume").code == 0);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 3);
  CHECK(log[2]["status"] == "ok");
  // A mesh without UVs cannot keep UV seams: that file fails, with the reason.
  CHECK(run(cmd + " --keep-uv-seams").code == 2);
  log = read_log(out / "batch.jsonl");
  REQUIRE(log.size() == 1);
  CHECK(log[0]["error"].get<std::string>().find("no UVs") != std::string::npos);
}

TEST_CASE("batch --candidates K: the same outputs as cut --candidates K; a new K redoes the files", "[batch]") {
  const fs::path out = fs::path(dir()) / "cand";
  const fs::path in = fs::path(dir()) / "cand-in";
  fs::create_directories(in);
  fs::copy_file(kExample, in / "capsule.obj", fs::copy_options::overwrite_existing);
  const std::string cmd = "batch " + in.string() + " --out " + out.string() + " --jobs 1 --seed 3";
  Run r = run(cmd + " --candidates 4");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string cut_obj = dir() + "/cand-cut.obj";
  REQUIRE(run("cut -q " + (in / "capsule.obj").string() + " -o " + cut_obj + " --seed 3 --candidates 4").code == 0);
  CHECK(slurp((out / "capsule.obj").string()) == slurp(cut_obj));
  r = run(cmd + " --candidates 4 --resume");
  REQUIRE(r.code == 0);
  CHECK(read_log(out / "batch.jsonl").back()["status"] == "skipped");
  r = run(cmd + " --candidates 2 --resume");
  REQUIRE(r.code == 0);
  CHECK(read_log(out / "batch.jsonl").back()["status"] == "ok");  // other options: redone
  CHECK(run(cmd + " --candidates 2 --greedy").code != 0);
}
