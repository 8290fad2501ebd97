// `seamgen batch LIST_OR_DIR --out DIR [--jobs N] [--shard K/N] [--resume]
// [cut options]`: the pipeline of `seamgen cut` over many files, unattended.
//
// Inputs. LIST_OR_DIR is a folder, searched recursively for the mesh files
// the CLI reads (kMeshExtensions, any letter case; names starting with '.'
// and the --out folder are skipped, symbolic links to folders are not
// followed), or a text file with one path per line ('#' comments and blank
// lines ignored; a relative path is taken from the list file's folder). Each
// input has a relative path: its path under the folder, or the path as the
// list writes it (an absolute path or one that climbs out with "..": the
// absolute path without its root).
//
// Outputs, for an input with relative path P (its extension removed: S):
//   DIR/S.obj           the mesh with UVs (as `cut -o`)
//   DIR/S.seams.json    the final seams (as `cut --seams`)
//   DIR/S.report.json   repairs, atlas, metrics (as `cut --report`)
// A glTF input (.gltf / .glb) gives DIR/S.gltf or DIR/S.glb (the asset with
// the new UVs, as `cut in.glb -o out.glb`, `--uv-set` honoured) and
// DIR/S.report.json; no seams JSON.
// When two inputs share S (a.obj and a.ply), both keep their extension
// (DIR/a.obj.obj, DIR/a.ply.obj, ...). Each output is written atomically;
// when a file fails, none of its outputs is left in DIR (outputs of an
// earlier run included), so every output in DIR belongs to an "ok" line.
//
// Log: DIR/batch.jsonl (DIR/batch.shard-K-of-N.jsonl with --shard, so the
// machines of a job array never write one file), one JSON object per line,
// appended and flushed as each file finishes: path, input, status ("ok",
// "error", "skipped"), error (message or null), outputs, triangles, charts,
// seams (final seam edges), added_edges, valid, validity, distortion,
// angle_preservation, seconds, input_size, input_mtime, options. Without
// --resume the log is started afresh.
//
// --resume: a file is skipped (status "skipped") when some batch*.jsonl in
// DIR, of any shard, holds an "ok" line for its relative path with the same
// input size, modification time and cut options, and its three outputs
// exist. Everything else (failed, new, changed, never finished) is redone.
//
// --shard K/N (1 <= K <= N): this run takes the files whose relative path P
// has FNV-1a-64(P as UTF-8 bytes, '/' separators) mod N == K - 1. The split
// depends on each path alone, never on the rest of the list, so machines
// that list a folder at slightly different moments still agree; shards
// 1/N..N/N together take every file exactly once.
//
// --jobs N: files processed in parallel by N threads (0 = one per core);
// each file is decoded on one thread, with that thread's own Session and the
// one shared, read-only model. The outputs do not depend on N.
//
// --file-timeout S, --file-memory MIB (defaults 600 s, 4096 MiB; 0 = no
// limit): files are cut in worker processes (this binary's hidden
// `batch-worker` subcommand, started by fork + exec, one per --jobs thread
// and kept from file to file), each with an address-space limit of MIB; a
// worker still busy with a file after S seconds is killed. The worker reads
// the input and returns the outputs' bytes on a pipe; only the batch writes
// into DIR, so a file that hangs, crashes or runs out of memory leaves
// nothing there, is logged as an error ("stopped after the time limit",
// "crashed (signal 11, SIGSEGV)", "ran out of memory"), the next file gets a
// fresh worker and the batch goes on. With both limits 0 the files are cut inside the batch
// process (faster for very many tiny files; one bad file can then stall or
// end the whole run).
//
// Exit status: 0 when every file is ok or skipped (also when this shard has
// no files); kExitSomeFailed (2) when any file failed, after all files were
// processed; 1 when the batch cannot run at all (no inputs, unreadable list,
// DIR not writable); CLI11's codes for bad arguments.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "commands.h"
#include "pipeline.h"
#include "seamgen/seamgen.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kExitSomeFailed = 2;
// The extensions the CLI reads (load_mesh_file and glTF; lower case).
const char* const kMeshExtensions[] = {".obj", ".off", ".ply", ".stl", ".gltf", ".glb"};

struct BatchArgs {
  std::string input;
  std::string out;
  int jobs = 1;
  std::string shard;  // "K/N"; "" = all
  bool resume = false;
  bool quiet = false;
  double file_timeout = 600;  // seconds per file in its worker; 0 = none
  long file_memory = 4096;    // MiB of address space per worker; 0 = none
  CutArgs cut;        // the cut options; input/outputs are filled per file
};

struct Item {
  std::string input;  // the path opened
  std::string rel;    // relative path, '/' separators
  std::string stem;   // the outputs' path without suffix, relative to DIR
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool is_mesh_name(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  return std::any_of(std::begin(kMeshExtensions), std::end(kMeshExtensions),
                     [&](const char* e) { return ext == e; });
}

uint64_t fnv1a64(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::vector<Item> scan_folder(const fs::path& root, const fs::path& out) {
  std::vector<Item> items;
  std::error_code ec;
  auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw std::runtime_error(root.string() + ": cannot list folder (" + ec.message() + ")");
  for (auto end = fs::recursive_directory_iterator(); it != end; it.increment(ec)) {
    if (ec) throw std::runtime_error(root.string() + ": cannot list folder (" + ec.message() + ")");
    const fs::path& p = it->path();
    const bool hidden = !p.filename().empty() && p.filename().string()[0] == '.';
    std::error_code e2;
    if (it->is_directory(e2)) {
      if (hidden || fs::equivalent(p, out, e2)) it.disable_recursion_pending();
      continue;
    }
    if (hidden || !is_mesh_name(p) || !it->is_regular_file(e2)) continue;
    items.push_back({p.string(), p.lexically_relative(root).generic_string(), ""});
  }
  return items;
}

std::vector<Item> read_list(const fs::path& list) {
  std::ifstream f(list, std::ios::binary);
  if (!f) throw std::runtime_error(list.string() + ": cannot open for reading");
  const fs::path base = list.parent_path();
  std::vector<Item> items;
  std::set<std::string> seen;
  std::string line;
  while (std::getline(f, line)) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    size_t b = 0;
    while (b < line.size() && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
    line = line.substr(b);
    if (line.empty() || line[0] == '#') continue;
    const fs::path p = fs::path(line).lexically_normal();
    const fs::path opened = p.is_absolute() ? p : (base / p).lexically_normal();
    std::string rel = p.generic_string();
    if (p.is_absolute() || rel == ".." || rel.rfind("../", 0) == 0) {
      fs::path abs = fs::absolute(opened).lexically_normal();
      rel = abs.relative_path().generic_string();
    }
    if (!seen.insert(rel).second) continue;  // listed twice
    items.push_back({opened.string(), rel, ""});
  }
  return items;
}

// The suffixes of an input's outputs: glTF in, glTF out (same container)
// plus a report; no seams JSON (its vertex ids would name one mesh of a
// multi-mesh asset). Otherwise OBJ, seams JSON, report.
std::vector<std::string> output_suffixes(const std::string& input) {
  if (api::is_gltf_path(input)) return {api::is_glb_path(input) ? ".glb" : ".gltf", ".report.json"};
  return {".obj", ".seams.json", ".report.json"};
}

// Output stems: the relative path without its extension, or with it where
// two inputs would share one stem; then, where an output name is still
// taken by another input's output (a.obj and a.obj.obj, or names that differ
// only in case), "~2", "~3", ... is appended until every output file of the
// run is distinct. Deterministic: items are in sorted order.
void assign_stems(std::vector<Item>& items) {
  std::map<std::string, int> uses;
  auto stem_of = [](const std::string& rel) {
    const fs::path p(rel);
    return (p.parent_path() / p.stem()).generic_string();
  };
  for (const Item& it : items) ++uses[lower(stem_of(it.rel))];
  for (Item& it : items) it.stem = uses[lower(stem_of(it.rel))] > 1 ? it.rel : stem_of(it.rel);
  std::set<std::string> taken;
  auto names = [](const std::string& stem, const std::string& input) {
    std::vector<std::string> n;
    for (const std::string& suf : output_suffixes(input)) n.push_back(lower(stem + suf));
    return n;
  };
  for (const Item& it : items)  // the plain names first: they keep them
    for (const std::string& n : names(it.stem, it.input)) taken.insert(n);
  std::set<std::string> owned;
  for (Item& it : items) {
    auto free = [&](const std::string& stem) {
      for (const std::string& n : names(stem, it.input))
        if (owned.count(n)) return false;
      return true;
    };
    if (!free(it.stem)) {
      std::string base = it.stem;
      for (int k = 2;; ++k) {
        std::string cand = base + "~" + std::to_string(k);
        bool ok = free(cand);
        for (const std::string& n : names(cand, it.input)) ok = ok && !taken.count(n);
        if (ok) {
          it.stem = cand;
          break;
        }
      }
    }
    for (const std::string& n : names(it.stem, it.input)) owned.insert(n);
  }
}

std::string num(double x) {  // shortest text that reads back as x
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string options_fingerprint(const CutArgs& c) {
  std::ostringstream o;
  o << "weights=" << (c.weights.empty() ? std::string("embedded:") + api::default_model_name() : c.weights)
    << " seams=" << (c.uv_seams ? "uv" : "model") << " seed=" << c.seed
    << " temperature=" << (c.greedy ? std::string("greedy") : num(c.temperature)) << " margin=" << num(c.margin)
    << " weld=" << num(c.weld) << " uv_tol=" << num(c.uv_tol);
  if (c.uv_set != 0) o << " uv_set=" << c.uv_set;  // absent at defaults: earlier logs stay valid
  o << " encoder=" << (c.bf16_encoder ? "bf16" : "f32");  // always: a run with the other encoder is not done
  if (c.max_patch_tris != api::CutOptions{}.max_patch_tris) o << " max_patch_tris=" << c.max_patch_tris;
  if (c.keep_sharp > 0) o << " keep_sharp=" << num(c.keep_sharp);
  if (c.keep_uv_seams) o << " keep_uv_seams=1";
  if (c.merge_slivers > 0) o << " merge_slivers=" << num(c.merge_slivers);
  if (!c.rotate_charts) o << " rotate=0";
  if (c.uv_scale > 0) o << " uv_scale=" << num(c.uv_scale);
  if (c.candidates != 1) o << " candidates=" << c.candidates;
  if (!c.shared_atlas) o << " atlas_per_mesh=1";
  if (c.flatten_iterations != api::CutOptions{}.flatten_iterations) o << " flatten_iterations=" << c.flatten_iterations;
  // Always: the default was 4 before, and a log made under it is not done.
  o << " max_stretch=" << num(c.max_stretch);
  if (c.merge_tiny != 0) o << " merge_tiny=" << c.merge_tiny;  // absent at 0: logs from before the clean-up
  if (c.pack_splits != api::CutOptions{}.pack_splits) o << " pack_splits=" << c.pack_splits;
  if (c.straighten_strips) o << " straighten_strips=1";  // absent when off: logs from before the straightening
  return o.str();
}

struct Fingerprint {
  long long size = -1, mtime = 0;  // bytes; modification time in ns since the Unix epoch
};

Fingerprint input_fingerprint(const std::string& path) {
  Fingerprint f;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return f;
  f.size = static_cast<long long>(st.st_size);
  f.mtime = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return f;
}

std::string dump_line(const nlohmann::json& j) {
  // Paths need not be UTF-8: invalid bytes become U+FFFD rather than throwing.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// Relative path → its latest "ok" record, from every batch*.jsonl in DIR.
std::map<std::string, nlohmann::json> finished_records(const fs::path& out) {
  std::map<std::string, nlohmann::json> ok;
  std::error_code ec;
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("batch", 0) == 0 && e.path().extension() == ".jsonl") logs.push_back(e.path());
  }
  std::sort(logs.begin(), logs.end());
  for (const fs::path& log : logs) {
    std::ifstream f(log, std::ios::binary);
    std::string line;
    while (std::getline(f, line)) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);  // a torn last line is skipped
      if (!j.is_object() || !j.contains("path") || !j["path"].is_string() || j.value("status", "") != "ok")
        continue;
      ok[j["path"].get<std::string>()] = j;
    }
  }
  return ok;
}

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

// Progress on stderr: a bar redrawn in place on a terminal, one plain line
// per file otherwise. Called under the log mutex.
class Progress {
 public:
  Progress(size_t total, bool quiet)
      : total_(total), quiet_(quiet), tty_(::isatty(2) == 1), t0_(std::chrono::steady_clock::now()) {}

  void file_done(const std::string& rel, const std::string& status, const std::string& detail) {
    ++done_;
    if (status == "error") ++failed_;
    if (status != "skipped") ++processed_;
    if (quiet_) return;
    const double el = elapsed();
    if (tty_) {
      if (status == "error") std::cerr << "\r\33[K" << "seamgen: batch: " << rel << ": error: " << detail << "\n";
      draw(el);
    } else {
      std::cerr << "seamgen: batch [" << done_ << "/" << total_ << "] " << rel << ": " << status;
      if (!detail.empty()) std::cerr << (status == "error" ? ": " : " (") << detail << (status == "error" ? "" : ")");
      std::cerr << "\n";
    }
    std::cerr.flush();
  }

  void finish() {
    if (!quiet_ && tty_ && total_) std::cerr << "\n";
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  void draw(double el) {
    const int width = 30;
    const int fill = total_ ? static_cast<int>(width * done_ / total_) : width;
    const double rate = el > 0 ? processed_ / el : 0;
    const double left = rate > 0 ? (total_ - done_) / rate : -1;
    char head[160];
    std::snprintf(head, sizeof head, "] %zu/%zu files  %.2f files/s  %s left", done_, total_, rate,
                  done_ == total_ ? "0:00" : format_duration(left).c_str());
    std::cerr << "\r\33[Kseamgen: batch [" << std::string(fill, '#') << std::string(width - fill, '.') << head;
    if (failed_) std::cerr << "  " << failed_ << " failed";
  }

  size_t total_, done_ = 0, failed_ = 0, processed_ = 0;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_;
};

// ─── worker processes ─────────────────────────────────────────────────────
// A job travels as one JSON line on the worker's stdin, every path
// hex-encoded (paths need not be UTF-8); the worker answers on stdout with one JSON line
// {"error": msg} or {"summary": {...}, "sizes": [n, ...]} followed by the
// outputs' bytes, in the order of CutResult::outputs.

std::string hex(const std::string& s) {
  static const char* d = "0123456789abcdef";
  std::string h;
  for (unsigned char c : s) h += d[c >> 4], h += d[c & 15];
  return h;
}

std::string unhex(const std::string& h) {
  auto v = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  std::string s;
  for (size_t i = 0; i + 1 < h.size(); i += 2) s += static_cast<char>(v(h[i]) * 16 + v(h[i + 1]));
  return s;
}

std::string job_json(const CutArgs& c) {
  nlohmann::json j = {{"input", hex(c.input)},       {"output", hex(c.output)},     {"seams", hex(c.seams_out)},
                      {"report", hex(c.report_out)}, {"weights", hex(c.weights)},   {"seed", c.seed},
                      {"temperature", c.temperature}, {"greedy", c.greedy},         {"bf16", c.bf16_encoder},
                      {"max_patch_tris", c.max_patch_tris}, {"uv_seams", c.uv_seams}, {"margin", c.margin},
                      {"weld", c.weld},              {"uv_tol", c.uv_tol},          {"uv_set", c.uv_set},
                      {"keep_sharp", c.keep_sharp},  {"keep_uv_seams", c.keep_uv_seams},
                      {"merge_slivers", c.merge_slivers}, {"rotate", c.rotate_charts},
                      {"uv_scale", c.uv_scale},      {"candidates", c.candidates},
                      {"shared_atlas", c.shared_atlas}, {"flatten_iterations", c.flatten_iterations},
                      {"max_stretch", c.max_stretch}, {"pack_splits", c.pack_splits},
                      {"merge_tiny", c.merge_tiny}, {"straighten_strips", c.straighten_strips}};
  return j.dump();
}

CutArgs job_from_json(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  CutArgs c;
  c.input = unhex(j.at("input"));
  c.output = unhex(j.at("output"));
  c.seams_out = unhex(j.at("seams"));
  c.report_out = unhex(j.at("report"));
  c.weights = unhex(j.at("weights"));
  c.seed = j.at("seed");
  c.temperature = j.at("temperature");
  c.greedy = j.at("greedy");
  c.bf16_encoder = j.at("bf16");
  c.max_patch_tris = j.at("max_patch_tris");
  c.uv_seams = j.at("uv_seams");
  c.margin = j.at("margin");
  c.weld = j.at("weld");
  c.uv_tol = j.at("uv_tol");
  c.uv_set = j.at("uv_set");
  c.keep_sharp = j.at("keep_sharp");
  c.keep_uv_seams = j.at("keep_uv_seams");
  c.merge_slivers = j.at("merge_slivers");
  c.rotate_charts = j.at("rotate");
  c.uv_scale = j.at("uv_scale");
  c.candidates = j.at("candidates");
  c.shared_atlas = j.at("shared_atlas");
  c.flatten_iterations = j.at("flatten_iterations");
  c.max_stretch = j.at("max_stretch");
  c.pack_splits = j.at("pack_splits");
  c.merge_tiny = j.at("merge_tiny");
  c.straighten_strips = j.at("straighten_strips");
  c.threads = 1;
  c.quiet = true;
  return c;
}

nlohmann::json summary_json(const api::FileCutSummary& s) {
  return {{"triangles", s.triangles}, {"charts", s.charts},       {"seams", s.seam_edges},
          {"added_edges", s.added_edges}, {"valid", s.valid},     {"validity", s.validity},
          {"distortion", s.distortion}, {"angle_preservation", s.angle_preservation}};
}

bool write_all(int fd, const std::string& bytes) {
  for (size_t at = 0; at < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

// `seamgen batch-worker`: reads one job (a JSON line) after another from
// stdin and answers each on stdout (see above), until stdin ends.
void run_worker() {
  std::string job;
  while (std::getline(std::cin, job)) {
    nlohmann::json head;
    std::string payload;
    try {
      const CutArgs c = job_from_json(job);
      const CutResult r = cut_pipeline(c);
      nlohmann::json sizes = nlohmann::json::array();
      for (const auto& [path, bytes] : r.outputs) {
        sizes.push_back(bytes.size());
        payload += bytes;
      }
      head = {{"summary", summary_json(r.summary)}, {"sizes", sizes}};
    } catch (const std::bad_alloc&) {
      head = {{"error", "out of memory"}, {"oom", true}};
      payload.clear();
    } catch (const std::exception& e) {
      head = {{"error", e.what()}};
      // the library's word for a std::bad_alloc it caught (e.g. loading the model)
      if (std::string(e.what()) == "out of memory") head["oom"] = true;
      payload.clear();
    }
    if (!write_all(1, dump_line(head)) || !write_all(1, payload)) throw ExitStatus{1};
  }
}

// AddressSanitizer reserves terabytes of address space for its shadow
// memory, so under it (the sanitizer build of the tests) no address-space
// limit is set.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressLimit = false;
#else
constexpr bool kAddressLimit = true;
#endif

struct WorkerLimits {
  double seconds = 0;  // 0 = none
  long mib = 0;        // 0 = none
};

// One worker process (`exe batch-worker`), started on first use and kept
// for the next file; a worker that failed a file (time limit, crash, broken
// answer) is ended, and the next file starts a fresh one. The memory limit
// is the worker's address space; the time limit runs per file.
class Worker {
 public:
  Worker(std::string exe, WorkerLimits lim) : exe_(std::move(exe)), lim_(lim) {}
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker() { stop(false); }

  // The answer to job c (head JSON, outputs' bytes in CutResult order), or
  // throws with the reason, the input named.
  std::pair<nlohmann::json, std::vector<std::string>> run(const CutArgs& c) {
    if (pid_ <= 0) start();
    const std::string job = job_json(c) + "\n";
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(lim_.seconds));
    std::string fail;  // why the worker is gone, "" while it answers
    if (!write_all(to_, job)) fail = "gone";
    nlohmann::json head;
    size_t total = 0;
    bool have_head = false;
    while (fail.empty()) {
      if (!have_head) {
        const size_t nl = buf_.find('\n');
        if (nl != std::string::npos) {
          head = nlohmann::json::parse(buf_.substr(0, nl), nullptr, false);
          buf_.erase(0, nl + 1);
          if (head.is_discarded() || !head.is_object()) {
            fail = "garbled";
            break;
          }
          have_head = true;
          if (head.contains("sizes"))
            for (const auto& n : head["sizes"]) total += n.get<size_t>();
        }
      }
      if (have_head && buf_.size() >= total) break;
      const int r = read_some(deadline);
      if (r == 0) fail = "timeout";
      if (r < 0) fail = "gone";
    }
    if (!fail.empty()) {
      const bool timed_out = fail == "timeout";
      const int status = stop(true);
      std::string why;
      if (timed_out) {
        char msg[96];
        std::snprintf(msg, sizeof msg, "stopped after the time limit of %g s (--file-timeout)", lim_.seconds);
        why = msg;
      } else if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        const char* abbrev = sigabbrev_np(sig);
        why = "crashed (signal " + std::to_string(sig) + (abbrev ? std::string(", SIG") + abbrev : std::string()) + ")";
        if (lim_.mib > 0 && kAddressLimit) why += "; perhaps out of memory under --file-memory " + std::to_string(lim_.mib) + " MiB";
      } else if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
        why = "the worker process could not start" +
              (lim_.mib > 0 ? " (is --file-memory " + std::to_string(lim_.mib) + " MiB too small?)" : std::string());
      } else {
        why = "the worker process failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
      }
      throw std::runtime_error(c.input + ": " + why);
    }
    if (head.contains("error")) {
      std::string e = head["error"].get<std::string>();
      buf_.clear();
      if (head.value("oom", false) || e.find("bad_alloc") != std::string::npos) {
        stop(true);  // a fresh worker for the next file: this one's heap may be in pieces
        e = c.input + ": ran out of memory" +
            (lim_.mib > 0 && kAddressLimit ? " (limit " + std::to_string(lim_.mib) + " MiB, --file-memory)" : std::string());
      }
      throw std::runtime_error(e);
    }
    std::vector<std::string> bytes;
    size_t at = 0;
    for (const auto& n : head.at("sizes")) {
      const size_t k = n.get<size_t>();
      bytes.push_back(buf_.substr(at, k));
      at += k;
    }
    buf_.erase(0, at);
    return {head, bytes};
  }

 private:
  void start() {
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0) throw std::runtime_error("cannot start a worker process (pipe)");
    if (::pipe2(out, O_CLOEXEC) != 0) {
      ::close(in[0]), ::close(in[1]);
      throw std::runtime_error("cannot start a worker process (pipe)");
    }
    const char* argv[] = {exe_.c_str(), "batch-worker", nullptr};
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(in[0]), ::close(in[1]), ::close(out[0]), ::close(out[1]);
      throw std::runtime_error("cannot start a worker process (fork)");
    }
    if (pid == 0) {  // only async-signal-safe calls until exec
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, 2);
      struct rlimit core {0, 0};
      ::setrlimit(RLIMIT_CORE, &core);
      if (lim_.mib > 0 && kAddressLimit) {
        const rlim_t bytes = static_cast<rlim_t>(lim_.mib) << 20;
        struct rlimit as {bytes, bytes};
        ::setrlimit(RLIMIT_AS, &as);
      }
      ::execv(exe_.c_str(), const_cast<char* const*>(argv));
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    pid_ = pid;
    to_ = in[1];
    from_ = out[0];
    buf_.clear();
  }

  // Reads what the worker sent into buf_: > 0 bytes read, 0 at the
  // deadline, < 0 when the worker closed its end.
  int read_some(std::chrono::steady_clock::time_point deadline) {
    char tmp[1 << 16];
    for (;;) {
      int wait_ms = -1;
      if (lim_.seconds > 0) {
        const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
        if (left <= 0) return 0;
        wait_ms = static_cast<int>(std::min(left * 1000 + 1, 60000.0));
      }
      struct pollfd p {from_, POLLIN, 0};
      const int r = ::poll(&p, 1, wait_ms);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) return -1;
      if (r == 0) continue;
      const ssize_t n = ::read(from_, tmp, sizeof tmp);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return -1;
      buf_.append(tmp, static_cast<size_t>(n));
      return 1;
    }
  }

  // Ends the worker (killed when `kill`, else by closing its stdin) and
  // returns its wait status.
  int stop(bool kill) {
    if (pid_ <= 0) return 0;
    if (kill) ::kill(pid_, SIGKILL);
    ::close(to_);
    ::close(from_);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    buf_.clear();
    return status;
  }

  std::string exe_;
  WorkerLimits lim_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string buf_;
};

void remove_outputs(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
    std::error_code ec;
    fs::remove(p, ec);
  }
}

void run_batch(BatchArgs a) {
  // Shard.
  int shard_k = 1, shard_n = 1;
  if (!a.shard.empty()) {
    char slash = 0, extra = 0;
    std::istringstream s(a.shard);
    if (!(s >> shard_k >> slash >> shard_n) || slash != '/' || (s >> extra) || shard_n < 1 || shard_k < 1 ||
        shard_k > shard_n)
      throw std::runtime_error("--shard " + a.shard + ": expected K/N with 1 <= K <= N");
  }

  // Output folder first: a recursive scan must not descend into it.
  const fs::path out(a.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw std::runtime_error(a.out + ": cannot create the output folder");

  std::vector<Item> items;
  if (fs::is_directory(a.input, ec))
    items = scan_folder(a.input, out);
  else if (fs::exists(a.input, ec))
    items = read_list(a.input);
  else
    throw std::runtime_error(a.input + ": no such file or folder");
  if (items.empty())
    throw std::runtime_error(a.input + (fs::is_directory(a.input, ec) ? ": no mesh files (.obj .off .ply .stl .gltf .glb) in this folder"
                                                          : ": the list names no files"));
  std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.rel < y.rel; });
  assign_stems(items);
  // No output may be an input (batch DIR --out DIR, or a list naming files
  // inside --out): refused before anything is written or removed.
  {
    FileSet inputs;
    for (const Item& it : items) inputs.add(it.input);
    for (const Item& it : items)
      for (const std::string& suf : output_suffixes(it.input)) {
        const std::string o = (out / (it.stem + suf)).string();
        if (inputs.contains(o))
          throw std::runtime_error(a.out + ": output " + o + " would overwrite an input file; choose an --out "
                                   "folder that holds none of the inputs");
      }
  }
  const size_t all = items.size();
  if (shard_n > 1) {
    std::vector<Item> mine;
    for (Item& it : items)
      if (fnv1a64(it.rel) % static_cast<uint64_t>(shard_n) == static_cast<uint64_t>(shard_k - 1))
        mine.push_back(std::move(it));
    items.swap(mine);
  }

  const std::string fingerprint = options_fingerprint(a.cut);
  const std::map<std::string, nlohmann::json> finished =
      a.resume ? finished_records(out) : std::map<std::string, nlohmann::json>{};

  const fs::path log_path =
      out / (shard_n > 1 ? "batch.shard-" + std::to_string(shard_k) + "-of-" + std::to_string(shard_n) + ".jsonl"
                         : std::string("batch.jsonl"));
  // Opened without truncating, then locked: a second batch writing the same
  // log is refused instead of tearing it; only the lock holder truncates.
  std::FILE* log = std::fopen(log_path.c_str(), "abe");  // close-on-exec: workers do not hold the lock
  if (!log) throw std::runtime_error(log_path.string() + ": cannot open the log for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log_guard(log, std::fclose);
  if (::flock(::fileno(log), LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error(log_path.string() + ": another seamgen batch is writing this output folder");
  if (!a.resume && ::ftruncate(::fileno(log), 0) != 0)
    throw std::runtime_error(log_path.string() + ": cannot truncate the log");

  const WorkerLimits limits{a.file_timeout, a.file_memory};
  const bool isolate = a.file_timeout > 0 || a.file_memory > 0;
  std::string self_exe;
  if (isolate) {
    ::signal(SIGPIPE, SIG_IGN);  // a worker that died shows as a failed write, not the end of the batch
    std::error_code e2;
    self_exe = fs::read_symlink("/proc/self/exe", e2).string();
    if (e2 || self_exe.empty())
      throw std::runtime_error("cannot find the seamgen binary for worker processes (/proc/self/exe); "
                               "run with --file-timeout 0 --file-memory 0");
  }

  // One worker process per job thread (started when first needed).
  std::vector<std::unique_ptr<Worker>> workers;

  std::mutex mu;  // guards the log, the progress and the counters
  Progress progress(items.size(), a.quiet);
  size_t n_ok = 0, n_err = 0, n_skip = 0;
  bool log_failed = false;
  auto record = [&](const nlohmann::json& j, const std::string& rel, const std::string& status,
                    const std::string& detail) {
    std::lock_guard<std::mutex> lock(mu);
    const std::string line = dump_line(j);
    if (std::fwrite(line.data(), 1, line.size(), log) != line.size() || std::fflush(log) != 0) log_failed = true;
    (status == "ok" ? n_ok : status == "error" ? n_err : n_skip)++;
    progress.file_done(rel, status, detail);
  };

  auto process = [&](const Item& it, int slot) {
    const auto t0 = std::chrono::steady_clock::now();
    // glTF in, glTF out (same container): DIR/S.gltf or DIR/S.glb + report; no
    // seams JSON (its vertex ids would name one mesh of a multi-mesh asset).
    const bool gltf = api::is_gltf_path(it.input);
    const std::vector<std::string> suf = output_suffixes(it.input);
    const std::string obj = (out / (it.stem + suf[0])).string();
    const std::string seams = gltf ? std::string() : (out / (it.stem + suf[1])).string();
    const std::string report = (out / (it.stem + suf.back())).string();
    const std::vector<std::string> outputs =
        gltf ? std::vector<std::string>{obj, report} : std::vector<std::string>{obj, seams, report};
    const Fingerprint fp = input_fingerprint(it.input);
    nlohmann::json j = {{"path", it.rel},
                        {"input", it.input},
                        {"outputs", gltf ? nlohmann::json{{"mesh", obj}, {"report", report}}
                                         : nlohmann::json{{"obj", obj}, {"seams", seams}, {"report", report}}},
                        {"input_size", fp.size},
                        {"input_mtime", fp.mtime},
                        {"options", fingerprint}};
    if (a.resume) {
      auto f = finished.find(it.rel);
      if (f != finished.end() && f->second.value("input_size", -2LL) == fp.size &&
          f->second.value("input_mtime", -2LL) == fp.mtime && f->second.value("options", "") == fingerprint &&
          std::all_of(outputs.begin(), outputs.end(), [](const std::string& p) {
            std::error_code e;
            return fs::is_regular_file(p, e);
          })) {
        j["status"] = "skipped";
        j["error"] = nullptr;
        j["reason"] = "finished in an earlier run";
        record(j, it.rel, "skipped", "");
        return;
      }
    }
    std::string status = "ok", error;
    try {
      CutArgs c = a.cut;
      c.input = it.input;
      c.output = obj;
      c.seams_out = seams;
      c.report_out = report;
      c.threads = 1;  // parallel over files, not over one file's parts
      c.quiet = true;
      CutResult r;
      nlohmann::json summary;
      if (isolate) {
        auto [head, bytes] = workers[slot]->run(c);
        if (bytes.size() != outputs.size()) throw std::runtime_error(it.input + ": the worker process sent other outputs");
        for (size_t k = 0; k < outputs.size(); ++k) r.outputs.push_back({outputs[k], std::move(bytes[k])});
        summary = head.at("summary");
      } else {
        r = cut_pipeline(c);
        summary = summary_json(r.summary);
      }
      fs::create_directories(fs::path(obj).parent_path());
      try {
        write_cut_outputs(r);
      } catch (...) {
        remove_outputs(outputs);
        throw;
      }
      for (const auto& [k, v] : summary.items()) j[k] = v;
    } catch (const std::exception& e) {
      status = "error";
      error = e.what();
    } catch (...) {
      status = "error";
      error = "unknown failure";
    }
    if (status == "error") remove_outputs(outputs);  // also an earlier run's: DIR holds ok files only
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["status"] = status;
    j["error"] = status == "ok" ? nlohmann::json(nullptr) : nlohmann::json(error);
    j["seconds"] = seconds;
    std::string detail = error;
    if (status == "ok") {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%d charts, %.3f s", j["charts"].get<int>(), seconds);
      detail = buf;
    }
    record(j, it.rel, status, detail);
  };

  int jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = static_cast<int>(std::min<size_t>(jobs, std::max<size_t>(items.size(), 1)));
  for (int t = 0; isolate && t < jobs; ++t) workers.push_back(std::make_unique<Worker>(self_exe, limits));
  std::atomic<size_t> next{0};
  auto worker = [&](int slot) {
    for (size_t i; (i = next.fetch_add(1)) < items.size();) process(items[i], slot);
  };
  if (jobs <= 1) {
    worker(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < jobs; ++t) pool.emplace_back(worker, t);
    for (std::thread& t : pool) t.join();
  }
  progress.finish();

  const double el = progress.elapsed();
  if (!a.quiet || n_err) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%zu files%s: %zu ok, %zu failed, %zu skipped in %.1f s (%.2f files/s)",
                  items.size(), shard_n > 1 ? (" (shard " + a.shard + " of " + std::to_string(all) + ")").c_str() : "",
                  n_ok, n_err, n_skip, el, el > 0 ? (n_ok + n_err) / el : 0.0);
    std::cerr << "seamgen: batch: " << buf << "; log " << log_path.string() << "\n";
  }
  if (log_failed) throw std::runtime_error(log_path.string() + ": writing the log failed (disk full?)");
  if (n_err) throw ExitStatus{kExitSomeFailed};
}

}  // namespace

void register_batch(CLI::App& root, Action& run) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* cmd = root.add_subcommand(
      "batch",
      "Run `cut` over a folder or a list of meshes: DIR/<path>.obj + .seams.json + .report.json per file and a "
      "JSON-lines log DIR/batch.jsonl; one failure never stops the run (exit 2 when any file failed)");
  cmd->add_option("input", args->input,
                  "A folder (searched recursively for .obj .off .ply .stl .gltf .glb) or a text file with one path per line")
      ->required();
  cmd->add_option("--out", args->out, "Output folder (created)")->required();
  cmd->add_option("-j,--jobs", args->jobs, "Files processed in parallel (0 = one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--shard", args->shard,
                  "K/N: only the files with FNV-1a-64(relative path) mod N = K-1 (for job arrays)");
  cmd->add_flag("--resume", args->resume,
                "Skip files whose log line says ok, with unchanged input and options and all outputs present");
  CutArgs& c = args->cut;
  cmd->add_flag("--uv-seams", c.uv_seams, "Use each mesh's own UV seams instead of the model's");
  cmd->add_option("--keep-sharp", c.keep_sharp,
                  "Edges whose faces' normals differ by more than DEG degrees are kept seams (0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 180.0));
  cmd->add_flag("--keep-uv-seams", c.keep_uv_seams, "Keep each mesh's own UV seams and let the model add to them");
  cmd->add_option("--merge-slivers", c.merge_slivers,
                  "Join charts less compact than C (0.1 = slivers and combs) to a neighbour when the union flattens")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--merge-tiny", c.merge_tiny,
                  "Join charts of at most N triangles of the model's seams to a neighbour when the union flattens "
                  "(as cut --merge-tiny; 0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  cmd->add_option("--candidates", c.candidates,
                  "Decode K sampled seam sets per part and keep the best (as cut --candidates); 1 = off")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->add_option("--flatten-iterations", c.flatten_iterations,
                  "ARAP steps after each chart's LSCM map (0 = LSCM only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--max-stretch", c.max_stretch, "Split a chart further while its area stretch stays above S")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  cmd->add_option("--pack-splits", c.pack_splits,
                  "Rounds of splitting the charts that span the square when that packs them larger (as cut "
                  "--pack-splits; 0 = off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
  cmd->add_option("--straighten-strips", c.straighten_strips,
                  "Lay out bent strips straight (as cut --straighten-strips; 0 = off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"0", "1"}));
  cmd->add_flag("!--atlas-per-mesh", c.shared_atlas,
                "glTF inputs: one atlas per mesh (default: meshes that share a material share one)");
  cmd->add_option("--weights", c.weights, "Model weights file (default: the model embedded in seamgen)");
  cmd->add_option("--seed", c.seed, "Sampling seed")->capture_default_str()->check(whole_number);
  cmd->add_option("--temperature", c.temperature, "Sampling temperature")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 10.0));
  cmd->add_flag("--greedy", c.greedy, "Greedy decoding (no sampling)");
  cmd->add_flag("!--f32-encoder", c.bf16_encoder,
                "f32 products in the per-part encoder: the reference numerics (the same seams as the trainer's "
                "sampler); the default is bf16 products, faster, the same seam quality");
  cmd->add_flag("--bf16-encoder", c.bf16_encoder, "bf16 products in the per-part encoder (the default)")->group("");
  add_packing_options(cmd, c);
  cmd->add_option("--margin", c.margin, "Gap between charts in the [0,1] square")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.2));
  cmd->add_option("--weld-tolerance", c.weld, "Merge vertices closer than this fraction of the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--uv-tolerance", c.uv_tol, "UVs closer than this (relative to the UV extent) are equal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.1));
  cmd->add_option("--max-patch-tris", c.max_patch_tris,
                  "Parts with more triangles are decoded in patches of at most this many (0 = whole parts)")
      ->check(CLI::Range(0, 1 << 30));
  cmd->add_option("--uv-set", c.uv_set, "glTF inputs: TEXCOORD set of the new UVs (0 replaces TEXCOORD_0)")
      ->check(CLI::Range(0, 31));
  cmd->add_option("--file-timeout", args->file_timeout,
                  "Seconds one file may take in its worker process before it is stopped and logged as an error "
                  "(0 = no limit)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--file-memory", args->file_memory,
                  "MiB of memory one file's worker process may use (0 = no limit; with both limits 0 the files "
                  "are cut inside the batch process)")
      ->capture_default_str()
      ->check(CLI::Range(0L, 1L << 30));
  cmd->add_flag("-q,--quiet", args->quiet, "No progress; print only a summary when a file failed");
  cmd->callback([cmd, args, &run] {
    resolve_packing_options(cmd, args->cut);
    run = [args] { run_batch(*args); };
  });

  // The worker process of one file (see --file-timeout); not for users.
  CLI::App* w = root.add_subcommand("batch-worker", "");
  w->group("");
  w->callback([&run] { run = [] { run_worker(); }; });
}

}  // namespace seamgen::cli
