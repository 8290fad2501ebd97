// seamgen CLI: each subcommand registers itself on the root app and, when
// chosen, stores its action in `run`. Actions throw seamgen::Error (or any
// std::exception) on failure; main() prints one line and exits non-zero.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace seamgen::cli {

using Action = std::function<void()>;

void register_seams(CLI::App& root, Action& run);
void register_info(CLI::App& root, Action& run);
void register_dataset(CLI::App& root, Action& run);

// Writes `text` to `path` atomically: a temporary file next to it, then a
// rename, so a failure never leaves a half-written output. "-" is stdout.
void write_output(const std::string& path, const std::string& text);

}  // namespace seamgen::cli
