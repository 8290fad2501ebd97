// seamgen CLI: each subcommand registers itself on the root app and, when
// chosen, stores its action in `run`. Actions throw std::exception on
// failure; main() prints one line and exits non-zero. The commands use the
// public API only (seamgen/seamgen.h, seamgen/seamgen_io.h).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "seamgen/seamgen.h"

namespace seamgen::cli {

using Action = std::function<void()>;

void register_seams(CLI::App& root, Action& run);
void register_info(CLI::App& root, Action& run);
void register_eval(CLI::App& root, Action& run);
void register_cut(CLI::App& root, Action& run);

// Writes `text` to `path` atomically: a temporary file next to it, then a
// rename, so a failure never leaves a half-written output. "-" is stdout
// (a failed write is an error); a character device or FIFO is written
// through, never replaced; a symbolic link is kept and the file it names
// replaced.
void write_output(const std::string& path, const std::string& text);

// A path with what it is, for messages ("-o", "--seams", "input file").
struct NamedPath {
  std::string what;
  std::string path;
};
// Throws, before anything is written, when an output names one of the
// inputs or another output: the same file by device and inode where both
// exist (so ./a.obj, a hard link or a symbolic link are caught), else the
// same normalised path. Empty paths and "-" are skipped.
void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);
// The identities (device, inode) of existing files, to test many outputs
// against many inputs at once.
class FileSet {
 public:
  void add(const std::string& path);            // no-op for a path that does not exist
  bool contains(const std::string& path) const;  // false for a path that does not exist
 private:
  std::set<std::pair<unsigned long long, unsigned long long>> ids_;
};

// A CLI11 check for unsigned options: digits only ("-3" would wrap around).
inline std::string whole_number(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos ? std::string()
                                                                            : "'" + s + "' is not a whole number >= 0";
}

// `--up auto|x|y|z`: the preview's up axis (-1 = by the file's format, 0, 1, 2).
inline void add_up_option(CLI::App* cmd, int& axis) {
  cmd->add_option_function<std::string>(
         "--up",
         [&axis](const std::string& v) { axis = v == "auto" ? -1 : v == "x" ? 0 : v == "z" ? 2 : 1; },
         "The mesh's up axis for the preview's views: auto (default: z for STL, y for glTF and the others), "
         "y, z (many CAD and DCC exports) or x")
      ->check(CLI::IsMember({"auto", "x", "y", "z"}));
}

// Throws a failed call's message (main() prints it as one line).
inline void throw_if_failed(const api::Error& e) {
  if (e) throw std::runtime_error(e.message);
}

// The same for work on one file: the message starts with the file's name
// (prefixed "FILE: " unless the library's message already names it first).
inline void throw_if_failed(const api::Error& e, const std::string& file) {
  if (!e) return;
  if (e.message.compare(0, file.size(), file) == 0) throw std::runtime_error(e.message);
  throw std::runtime_error(file + ": " + e.message);
}

}  // namespace seamgen::cli
