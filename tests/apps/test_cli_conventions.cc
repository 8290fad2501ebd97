// The CLI's conventions: --version, `help SUBCOMMAND`, usage errors as one
// line naming the problem and where help is, exit 2 (file and data errors
// exit 1), unsigned options refusing negative numbers, file names once.
#include <catch2/catch.hpp>

#include "cli_util.h"

using namespace seamgen_cli_test;

namespace {

void check_usage_error(const Run& r, const std::string& needle, const std::string& help) {
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(r.err.rfind("seamgen: error: ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(needle) != std::string::npos);
  CHECK(r.err.find("see '" + help + " --help'") != std::string::npos);
}

}  // namespace

TEST_CASE("seamgen --version and help SUBCOMMAND", "[cli][conventions]") {
  const Run v = run("--version");
  CHECK(v.code == 0);
  CHECK(v.out.rfind("seamgen ", 0) == 0);
  CHECK(v.out.find("default model") != std::string::npos);
  const Run h = run("help cut");
  CHECK(h.code == 0);
  CHECK(h.out.find("--seams-from") != std::string::npos);
  CHECK(run("help").out.find("batch") != std::string::npos);
  check_usage_error(run("help nope"), "no subcommand 'nope'", "seamgen help");
}

TEST_CASE("usage errors exit 2 with one line", "[cli][conventions]") {
  check_usage_error(run("foo"), "unknown subcommand 'foo'", "seamgen");
  check_usage_error(run(""), "A subcommand is required", "seamgen");
  check_usage_error(run("cut"), "input is required", "seamgen cut");
  check_usage_error(run("cut '" + kExample + "' -o x.obj --no-such-option"), "--no-such-option", "seamgen cut");
  check_usage_error(run("cut '" + kExample + "' -o x.obj --seed -3"), "'-3' is not a whole number", "seamgen cut");
  check_usage_error(run("batch in --out out --seed -1"), "'-1' is not a whole number", "seamgen batch");
  // A data error stays exit 1.
  check_one_line_error(run("seams '" + dir() + "/missing.obj'"), "no such file");
}

TEST_CASE("a bad weights file is named once", "[cli][conventions]") {
  const Run r = run("cut '" + kExample + "' --weights '" + kExample + "' -o '" + dir() + "/w.obj' -q");
  check_one_line_error(r, "not a seamgen weights file");
  size_t n = 0;
  for (size_t p = r.err.find("capsule.obj"); p != std::string::npos; p = r.err.find("capsule.obj", p + 1)) ++n;
  CHECK(n == 1);
  CHECK(run("batch --help").out.find(".gltf .glb") != std::string::npos);
}
