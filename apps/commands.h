// seamgen CLI: each subcommand registers itself on the root app and, when
// chosen, stores its action in `run`. Actions throw std::exception on
// failure; main() prints one line and exits non-zero. The commands use the
// public API only (seamgen/seamgen.h, seamgen/seamgen_io.h).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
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
// rename, so a failure never leaves a half-written output. "-" is stdout.
void write_output(const std::string& path, const std::string& text);

// Throws a failed call's message (main() prints it as one line).
inline void throw_if_failed(const api::Error& e) {
  if (e) throw std::runtime_error(e.message);
}

}  // namespace seamgen::cli
