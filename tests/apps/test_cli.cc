// The seamgen binary end to end: outputs, help, and bad input.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.h"

namespace fs = std::filesystem;
using namespace seamgen_cli_test;


TEST_CASE("seamgen seams writes ChainingSeams JSON in input ids", "[cli]") {
  const std::string out = dir() + "/capsule.json";
  const Run r = run("seams " + kExample + " -o " + out);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(slurp(out));
  REQUIRE(j["seam_edges"].size() == 78);
  REQUIRE(j["chains"].size() == 6);
  REQUIRE(j["loops"].size() == 6);
  CHECK(j["loops"][0] == true);
  CHECK(j["loops"][5] == false);
  // ids are the file's own 0-based vertex indices
  const int nv = 384;
  for (const auto& e : j["seam_edges"]) {
    CHECK(e[0].get<int>() < e[1].get<int>());
    CHECK(e[1].get<int>() < nv);
  }
  // stdout by default, same content
  const Run s = run("seams -q " + kExample);
  CHECK(s.code == 0);
  CHECK(nlohmann::json::parse(s.out) == j);
  CHECK(s.err.empty());
}

TEST_CASE("seamgen --help describes the subcommands and their options", "[cli]") {
  const Run h = run("--help");
  CHECK(h.code == 0);
  CHECK(h.out.find("seams") != std::string::npos);
  CHECK(h.out.find("info") != std::string::npos);
  const Run s = run("seams --help");
  CHECK(s.code == 0);
  for (const char* opt : {"--output", "--weld-tolerance", "--uv-tolerance", "--quiet"}) CHECK(s.out.find(opt) != std::string::npos);
  CHECK(run("").code != 0);
  CHECK(run("frobnicate").code != 0);
}

TEST_CASE("bad input gives one line naming the file and the problem, exit 1", "[cli][errors]") {
  check_one_line_error(run("seams " + dir() + "/nope.obj"), "nope.obj: no such file");
  check_one_line_error(run("seams " + write("empty.obj", "")), "empty file");
  check_one_line_error(run("seams " + write("junk.obj", std::string("\x01\x02\x03\xff garbage\n\x00\x00", 16))),
                       "no faces");
  check_one_line_error(run("seams " + write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n")),
                       "not a finite number");
  check_one_line_error(run("seams " + write("noface.obj", "v 0 0 0\nv 1 0 0\n")), "no faces");
  check_one_line_error(run("seams " + write("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")),
                       "no texture coordinates");
  check_one_line_error(run("seams " + write("idx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")), "refers to vertex");
  check_one_line_error(run("seams " + kExample + " -o " + dir() + "/no/such/dir/out.json"), "does not exist");
  check_one_line_error(run("info " + write("w.sgw", "SEAMGENW\x01\x00")), "w.sgw");
}

TEST_CASE("a failed run leaves an existing output untouched and no temporary files", "[cli][errors]") {
  const std::string out = write("keep.json", "{\"previous\": true}\n");
  const Run r = run("seams " + write("bad.obj", "v 0 0 0\n") + " -o " + out);
  CHECK(r.code == 1);
  CHECK(slurp(out) == "{\"previous\": true}\n");
  // a successful run replaces it atomically
  CHECK(run("seams -q " + kExample + " -o " + out).code == 0);
  CHECK(nlohmann::json::parse(slurp(out)).contains("chains"));
  for (const auto& e : fs::directory_iterator(dir()))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}
