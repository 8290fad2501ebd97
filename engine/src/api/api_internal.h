// Inside the public API (api.cc, api_io.cc): the Engine's state and the one
// cut pipeline (repair → seams → atlas → metrics) that cut() and the file
// API (seamgen_io.h) share. Not installed.
#pragma once

#include <atomic>
#include <exception>
#include <new>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "atlas/atlas.h"
#include "base/error.h"
#include "mesh/mesh.h"
#include "eval/metrics.h"
#include "model/model.h"
#include "seamgen/seamgen.h"

namespace seamgen::api {

struct Engine::Impl {
  std::shared_ptr<const Model> model;
  std::string source;  // "embedded: models/default.sgw" or the weights path

  void run(const MeshInput& m, const CutOptions& o, CutResult& res) const;
};

namespace detail {

// Thrown inside the API and turned into an Error at the boundary.
struct Failure {
  Status status;
  std::string message;
};
[[noreturn]] void fail(Status s, std::string msg);
Status from_engine(ErrorCode c);

// Progress and log calls, serialised; cancellation requested by the
// progress callback is seen by every thread at its next check.
class Reporter {
 public:
  explicit Reporter(const CutOptions& o) : o_(o) {}

  void progress(Stage s, double pct);
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
  void check() const;
  void log(LogLevel level, const std::string& msg);
  bool logging() const { return static_cast<bool>(o_.log); }

 private:
  const CutOptions& o_;
  std::mutex mu_;
  double last_ = 0;
  std::atomic<bool> cancelled_{false};
  std::atomic<int> stage_{0};
};

// How a file cut names things in its messages ("" = the words of cut()).
struct Names {
  std::string input;     // the mesh file
  std::string no_uvs;    // kInputUvs on a mesh without UVs after repair
  std::string edges;     // kEdges: the file the seam edges came from
  std::string keep;      // the file the kept seams came from ("" = by index)
  std::string forbid;    // the file the forbidden seams came from
};

// What the pipeline made, in engine types.
struct Cut {
  Mesh mesh;
  RepairReport repairs;
  int components = 0;
  bool reused = false;            // reuse_valid_uvs applied: nothing below is set
  std::vector<int> source_seams;  // Mesh edge ids, from the model, the UVs or the given edges
  std::vector<int> keep_edges, forbid_edges;  // the user's constraints (sorted Mesh edge ids)
  Atlas atlas;
  AtlasReport atlas_report;
  int added_edges = 0;
  UvMetrics metrics;              // of the atlas, when compute_metrics
  std::vector<CandidateScore> candidates;  // CutOptions::candidates > 1
};

// Which words an Error carries for an exception that is not a Failure or a
// seamgen::Error: the library's own ("out of memory", "unexpected error: …")
// or the exception's text as it is (the file API speaks the CLI's words).
enum class ErrorWords { kLibrary, kAsThrown };

// Runs f, turning every exception into an Error.
template <class F>
Error guarded(F&& f, ErrorWords words = ErrorWords::kLibrary) {
  const bool lib = words == ErrorWords::kLibrary;
  try {
    f();
    return {};
  } catch (const Failure& e) {
    return {e.status, e.message};
  } catch (const seamgen::Error& e) {
    return {from_engine(e.code()), e.what()};
  } catch (const std::bad_alloc& e) {
    return {Status::kInternal, lib ? "out of memory" : e.what()};
  } catch (const std::exception& e) {
    return {Status::kInternal, lib ? std::string("unexpected error: ") + e.what() : std::string(e.what())};
  } catch (...) {
    return {Status::kInternal, lib ? "unexpected error" : "unknown failure"};
  }
}

// Checks the options that do not depend on the mesh.
void check_options(const CutOptions& o);

// The pipeline on a validated InputMesh. `model` is needed for kModel only.
void cut_mesh(const Model* model, const InputMesh& in, const CutOptions& o, Reporter& rep, const Names& names,
              Cut& out);

}  // namespace detail
}  // namespace seamgen::api
