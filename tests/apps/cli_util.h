// Helpers for the end-to-end tests that run the seamgen binary.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace seamgen_cli_test {

inline const std::string kBin = std::string(SEAMGEN_BINARY_DIR) + "/seamgen";
inline const std::string kExample = std::string(SEAMGEN_SOURCE_DIR) + "/apps/examples/capsule.obj";

struct Run {
  int code;
  std::string out, err;
};

inline std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A temporary folder per test binary.
inline const std::string& dir() {
  static const std::string d = [] {
    std::string t = (std::filesystem::temp_directory_path() / "seamgen-cli-XXXXXX").string();
    return std::string(mkdtemp(t.data()));
  }();
  return d;
}

inline Run run(const std::string& args) {
  const std::string o = dir() + "/stdout", e = dir() + "/stderr";
  const int st = std::system((kBin + " " + args + " >" + o + " 2>" + e).c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

inline std::string write(const std::string& name, const std::string& text) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Exit 1 and exactly one stderr line "seamgen: error: ..." containing needle.
inline void check_one_line_error(const Run& r, const std::string& needle) {
  INFO(r.err);
  CHECK(r.code == 1);
  CHECK(r.err.rfind("seamgen: error: ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(needle) != std::string::npos);
}

}  // namespace seamgen_cli_test
