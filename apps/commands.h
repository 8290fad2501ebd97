// seamgen CLI: each subcommand registers itself on the root app and, when
// chosen, stores its action in `run`. Actions throw seamgen::Error (or any
// std::exception) on failure; main() prints one line and exits non-zero.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "seamgen/seamgen.h"

#include "seamgen/mesh.h"
#include "seamgen/metrics.h"
#include "seamgen/seams.h"

namespace seamgen::cli {

using Action = std::function<void()>;

void register_seams(CLI::App& root, Action& run);
void register_info(CLI::App& root, Action& run);
void register_dataset(CLI::App& root, Action& run);
void register_eval(CLI::App& root, Action& run);
void register_cut(CLI::App& root, Action& run);

// Shared JSON pieces (cmd_eval.cc, cmd_cut.cc).
nlohmann::json repair_report_json(const RepairReport& r);
// The seams JSON of `seamgen seams` / `cut --seams`: seam_edges, chains and
// loops in the input's vertex ids (a welded vertex named by its lowest id).
nlohmann::json seams_json(const Mesh& mesh, const std::vector<int>& seams, const std::vector<Chain>& chains);
nlohmann::json metrics_json(const UvMetrics& m, bool per_chart = false);
std::string validity_summary(const UvMetrics& m);  // "valid" or "not valid: 2 flipped, ..."
// The loop-induced part segmentation (loop_parts) as JSON: a part id per
// input face, numbered coarse to fine; chains are indices into `chains`.
nlohmann::json parts_json(const InputMesh& in, const Mesh& mesh, const std::vector<Chain>& chains);

// Writes `text` to `path` atomically: a temporary file next to it, then a
// rename, so a failure never leaves a half-written output. "-" is stdout.
void write_output(const std::string& path, const std::string& text);

// Throws a failed call's message (main() prints it as one line).
inline void throw_if_failed(const api::Error& e) {
  if (e) throw std::runtime_error(e.message);
}

}  // namespace seamgen::cli
