// seamgen — the public C++ API: learned UV seams and a valid UV atlas for a
// triangle mesh held in the caller's own arrays.
//
//   seamgen::api::MeshInput in;
//   in.positions = verts;  in.vertex_count = nv;          // 3 floats each
//   in.indices = tris;     in.triangle_count = nt;        // 3 uint32 each
//   seamgen::api::CutResult r;
//   seamgen::api::Error e = seamgen::api::cut(in, {}, &r);
//   if (!e) use(r.corner_uvs);  // 2 doubles per input triangle corner
//   else    report(e.message);
//
// This header is the whole surface: no Highway, TBB, Eigen, OpenMesh or
// engine-internal type appears in it, only the C++ standard library. The
// library never prints; messages go to CutOptions::log when one is set.
//
// Input: pointers + byte strides + counts (MeshInput), copied and validated
// on entry; nothing of the caller's is kept after the call returns.
// Output: everything is in the caller's ids — input vertex ids and input
// triangle ids (a triangle keeps its id even when the engine dropped it as
// degenerate or duplicate; it still gets UVs). On any error the result
// object is left as it was.
//
// Threads: an Engine is immutable after create() and may serve cut() calls
// from any number of threads at once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#if defined(_WIN32)
#define SEAMGEN_API
#elif defined(__GNUC__)
#define SEAMGEN_API __attribute__((visibility("default")))
#else
#define SEAMGEN_API
#endif

namespace seamgen::api {

// ─── errors ────────────────────────────────────────────────────────────────

enum class Status : int {
  kOk = 0,
  kInvalidArgument = 1,  // a bad option, stride, null pointer or seam edge
  kInvalidMesh = 2,      // out-of-range index, non-finite position, no usable face
  kIo = 3,               // a weights file missing or unreadable
  kFormat = 4,           // a weights file malformed
  kCancelled = 5,        // the progress callback returned false
  kInternal = 6,         // a bug in seamgen (please report it with the mesh)
};

// "ok", "invalid argument", "invalid mesh", "i/o error", "format error",
// "cancelled", "internal error"; "unknown status" otherwise.
SEAMGEN_API const char* status_string(Status status);

// The outcome of a call: status kOk and an empty message, or a failure with
// a one-line message naming the element and the problem, e.g.
// "triangle 7, corner 2: vertex index 12 is out of range (8 vertices)".
struct Error {
  Status status = Status::kOk;
  std::string message;
  bool ok() const { return status == Status::kOk; }
  explicit operator bool() const { return !ok(); }  // true on failure
};

// ─── input ─────────────────────────────────────────────────────────────────

enum class RealType : int { kFloat32 = 0, kFloat64 = 1 };
enum class IndexType : int { kUInt32 = 0, kInt32 = 1, kUInt16 = 2, kInt64 = 3 };
enum class UvLayout : int {
  kNone = 0,       // no UVs
  kPerVertex = 1,  // one UV per input vertex (uv i at uvs + i × uv_stride)
  kPerCorner = 2,  // one UV per triangle corner (corner k of triangle t at uvs + (3t + k) × uv_stride)
};

// A triangle mesh as the caller holds it. Strides are in bytes between
// consecutive elements; 0 means tightly packed. A stride smaller than its
// element is an error. Pointers need no alignment.
struct MeshInput {
  // Vertex i is at positions + i × position_stride: x, y, z of position_type.
  const void* positions = nullptr;  // default null: must be set when vertex_count > 0
  RealType position_type = RealType::kFloat32;  // default float
  size_t position_stride = 0;       // default 0 = 3 × sizeof(element)
  size_t vertex_count = 0;          // default 0

  // Triangle t is at indices + t × triangle_stride: three vertex ids of
  // index_type, counter-clockwise seen from outside (the engine re-winds
  // faces that disagree with their neighbours and reports it).
  const void* indices = nullptr;    // default null: must be set when triangle_count > 0
  IndexType index_type = IndexType::kUInt32;  // default uint32
  size_t triangle_stride = 0;       // default 0 = 3 × sizeof(index)
  size_t triangle_count = 0;        // default 0; at least 1 triangle is needed

  // Optional UVs: read seams from them (SeamSource::kInputUvs) or keep them
  // when they already form a valid atlas (CutOptions::reuse_valid_uvs).
  const void* uvs = nullptr;        // default null (no UVs)
  RealType uv_type = RealType::kFloat32;  // default float
  size_t uv_stride = 0;             // default 0 = 2 × sizeof(element)
  UvLayout uv_layout = UvLayout::kNone;   // default none; uvs are ignored then
};

// ─── options ───────────────────────────────────────────────────────────────

enum class Stage : int {
  kPrepare = 0,  // copy, validate, weld and repair the mesh
  kSeams = 1,    // seams from the model (per connected component), the UVs or the given edges
  kAtlas = 2,    // cut, flatten and pack charts
  kMetrics = 3,  // quality and validity of the result
  kDone = 4,     // called once with 100 when the result is complete
};
SEAMGEN_API const char* stage_string(Stage stage);  // "prepare", "seams", "atlas", "metrics", "done"

enum class LogLevel : int { kDebug = 0, kInfo = 1, kWarning = 2 };

// Progress: the stage and the percent of the whole call done (0–100, never
// decreasing). It may be called from any thread (components are decoded on
// worker threads), but never from two threads at once. Return false to
// cancel: the call stops at the next check (between stages and between
// connected components) and returns Status::kCancelled.
using ProgressFn = std::function<bool(Stage stage, double percent)>;
// Log lines (no trailing newline); like progress, from any thread, never two
// at once. Without a sink, messages are dropped: seamgen never prints.
using LogFn = std::function<void(LogLevel level, std::string_view message)>;

enum class SeamSource : int {
  kModel = 0,     // the learned model (the engine's weights)
  kInputUvs = 1,  // where the input UVs are discontinuous (needs MeshInput UVs)
  kEdges = 2,     // CutOptions::seam_edges
};

struct CutOptions {
  // Where the seams come from. Default kModel.
  SeamSource seams = SeamSource::kModel;
  // For kEdges: input vertex id pairs. An edge between two welded positions
  // takes every mesh edge between their copies. Default empty.
  std::vector<std::array<uint32_t, 2>> seam_edges;
  // When the input has a UV on every corner and they already form a valid
  // atlas (every triangle mapped inside [0,1]², none flipped or zero-area,
  // no overlap), return them unchanged instead of cutting anew
  // (CutResult::reused_input_uvs). Default false.
  bool reuse_valid_uvs = false;

  // Model decoding (kModel). The result depends on seed, temperature,
  // greedy and the model only, never on threads.
  uint64_t seed = 0;          // default 0; component c uses a seed derived from it
  double temperature = 0.1;   // default 0.1; must be > 0 unless greedy
  bool greedy = false;        // default false: sampled; true = argmax decoding
  int threads = 0;            // components decoded in parallel; default 0 = all cores, 1 = the calling thread
  // Components with more triangles than this are divided into patches of at
  // most this many, each decoded on its own, the patch boundaries kept as
  // seams only where needed (divide-and-conquer decoding). Default 2000, the
  // training bound; 0 = never divide (decode every component whole).
  int max_patch_tris = 2000;
  // Best of K: each part (up to max_patch_tris triangles) decodes this many
  // sampled seam sets side by side, flattens each into its own atlas and
  // keeps the one with the lowest sum of ranks over six criteria (lower is
  // better in each): area distortion, angle distortion (1 − angle
  // preservation), charts, seam length / √area, 1 − mean chart compactness,
  // jaggedness, each on a step (0.01; seam length 0.1, jaggedness 0.005) so
  // that differences below it tie; the first candidate (the seam set
  // candidates = 1 gives) wins a tie. CutResult::candidates lists every candidate's scores. Default 1 =
  // off; at most 16; > 1 needs sampling (greedy = false).
  int candidates = 1;

  // Seams the user steers (any seam source), input vertex id pairs like
  // seam_edges (an edge between two welded positions takes every mesh edge
  // between their copies); an edge both kept and forbidden is an error.
  // keep_seams: always seams of the result. With kModel they enter the
  // decoder first, in ChainingSeams order, and the model continues around
  // them; with the other sources they are added. Default empty.
  std::vector<std::array<uint32_t, 2>> keep_seams;
  // forbid_seams: never cut. The model cannot choose them, they are taken
  // out of the other sources' seams, and the atlas cuts one only where a
  // chart cannot become a flattenable disk otherwise (a handle inside a
  // forbidden region); CutResult::forced_edges lists those. Default empty.
  std::vector<std::array<uint32_t, 2>> forbid_seams;
  // Every interior edge whose faces' normals differ by more than this many
  // degrees is a kept seam too (the hard edges artists cut first), unless
  // forbidden. Default 0 = off; in (0, 180].
  double keep_sharp_degrees = 0;
  // The seams of the input's own UVs are kept seams too (the model adds to
  // them; needs MeshInput UVs; SeamSource::kInputUvs uses them alone).
  // Default false.
  bool keep_uv_seams = false;

  // Mesh repair.
  double weld_tolerance = 1e-6;  // default 1e-6: positions closer than this × bounding-box diagonal merge; 0 = exact equality
  double area_tolerance = 1e-7;  // default 1e-7: triangles with area < (this × diagonal)² are degenerate (dropped, still mapped)
  double uv_tolerance = 1e-5;    // default 1e-5: input UVs closer than this × UV extent are equal (kInputUvs, metrics)

  // Atlas.
  double margin = 0.005;          // default 0.005: gap between charts and to the border, in [0,1]² units; 0 = may touch
  double max_stretch = 2.0;       // default 2: charts whose area stretch stays above this are split further
  int flatten_iterations = 20;    // default 20: distortion-lowering (ARAP) steps after LSCM; 0 = LSCM only
  bool keep_holes = true;         // default true: a chart with holes keeps them when it flattens well
  bool rotate_charts = true;      // default true: charts may turn 90° (or tilt to their most square box) while packing; false: each stays in its smallest box's orientation
  // Seam clean-up: charts whose 3D compactness (4 pi area / perimeter^2) is
  // below this are joined to the neighbour they share the longest seam run
  // with, when the union stays a disk of at most pi integrated |Gaussian
  // curvature| (kept seams stay). Default 0 = off; 0.1 takes the slivers and
  // combs of the compactness metric.
  double merge_slivers = 0;
  // The same clean-up for charts of at most this many triangles (lone
  // triangles the seams cut out of a surface: confetti in the layout), on
  // the model's seams only (given seams are the user's own). Default 1;
  // 0 = off. Kept seams stay.
  int merge_tiny = 1;
  // A fixed texel density for every asset: UV units of [0,1] per unit of
  // mesh length (texels per unit / texture size in texels). Default 0 = the
  // largest scale that fits; a scale at which the charts do not fit is
  // kInvalidArgument.
  double uv_scale = 0;
  // Splits for packing: when charts that span nearly the whole square bound the
  // packing's scale (long strips leave a band of [0,1]² empty), each is split
  // in two across its length, through creases where it can (else straight
  // across in UV), in up to this many rounds; a round is kept only when its
  // halves flatten within max_stretch and the UV area grows by 10% per added
  // chart. Not with uv_scale. Default 3; 0 = off.
  int pack_splits = 3;
  // Bent strips laid out straight: a chart that is a long strip (four
  // corners, ends at least 4x shorter than its sides) flattened into an arc
  // or a chevron is laid out on a rectangle instead, as an artist
  // straightens a trim or a strap, when nothing flips, max_stretch holds
  // and the mean conformal distortion stays at most 1.25. Default true.
  bool straighten_strips = true;

  // Metrics.
  bool compute_metrics = true;    // default true; false leaves CutResult::metrics zero (faster on big meshes)

  ProgressFn progress;  // default none
  LogFn log;            // default none: messages are dropped
};

// ─── results ───────────────────────────────────────────────────────────────

// What the engine repaired on the way in (nothing is silent).
struct RepairSummary {
  size_t unreferenced_vertices = 0;  // input vertices no triangle uses
  size_t welded_vertices = 0;        // used vertices merged into another at the same position
  size_t degenerate_triangles = 0;   // repeated vertex or ~zero area: dropped (still mapped)
  size_t duplicate_triangles = 0;    // same vertices as an earlier triangle: dropped (still mapped)
  size_t double_sided_triangles = 0; // reversed copy of an earlier triangle: dropped (still mapped)
  size_t flipped_triangles = 0;      // re-wound to agree with their neighbours
  size_t nonmanifold_edges = 0;      // edges that had more than two triangles
  size_t split_vertices = 0;         // vertex copies made to separate fans
  size_t triangles = 0;              // triangles the engine worked on
};

// Quality of the result (see seamgen's metrics documentation: MeshTailor's
// definitions) and its validity.
struct Metrics {
  int charts = 0;
  double distortion = 0;          // mean area distortion, 1 = ideal
  double angle_preservation = 0;  // 1 = conformal
  double compactness = 0;         // mean over charts, 1 = disc
  double convexity = 0;           // mean over charts, 1 = convex
  double seam_length_per_sqrt_area = 0;
  double jaggedness = 0;
  double utilisation = 0;         // UV area of the charts / area of [0,1]² (0 when UVs were reused)
  int faces_without_uv = 0;
  int zero_area_uv = 0;
  int flipped = 0;
  int overlap_pairs = 0;
  int non_disk_charts = 0;        // reported, allowed (a panel may keep a hole)
  bool valid = false;             // every face mapped, none flipped or zero-area, no overlap
};

// One candidate seam set of one part (CutOptions::candidates > 1), scored
// on its own atlas of that part.
struct CandidateScore {
  int component = 0;              // the part (edge-connected component)
  int candidate = 0;              // 0 .. candidates − 1
  uint64_t seed = 0;              // its token draws' seed
  int seam_edges = 0;             // edges of the decoded seams
  int charts = 0;
  double distortion = 0;          // mean area distortion, 1 = ideal
  double angle_distortion = 0;    // 1 − angle preservation, 0 = conformal
  double seam_length_per_sqrt_area = 0;
  double compactness = 0;         // mean over charts, 1 = disc
  double jaggedness = 0;
  double rank_sum = 0;            // lowest wins
  bool chosen = false;
};

struct CutResult {
  size_t vertex_count = 0;        // of the input
  size_t triangle_count = 0;      // of the input
  // UV of corner k of input triangle t: corner_uvs[6t + 2k], [6t + 2k + 1],
  // in [0,1]². Every input triangle gets UVs, dropped ones too (from a kept
  // triangle at the same vertex).
  std::vector<double> corner_uvs;
  // Chart (UV island) of input triangle t, 0 ≤ chart < chart_count.
  std::vector<int32_t> triangle_chart;
  int chart_count = 0;
  // Final seams: pairs of input vertex ids (a < b; the lowest input id among
  // the vertices welded at each end), sorted. seam_edges[2i], seam_edges[2i+1].
  std::vector<uint32_t> seam_edges;
  // Per input triangle corner: 1 when the edge from corner k to corner
  // (k + 1) % 3 of triangle t (index 3t + k) is a final seam, else 0 (and 0
  // for dropped triangles). Input meshes that duplicate vertices per corner
  // (OBJ/glTF exports) get their seams here without any id juggling.
  std::vector<uint8_t> corner_edge_seam;
  // The seams before the atlas (from the model, the UVs or the given edges),
  // as input vertex id pairs like seam_edges; the atlas may add cuts, and
  // the seam clean-ups (merge_slivers, merge_tiny) remove some.
  std::vector<uint32_t> source_seam_edges;
  bool reused_input_uvs = false;  // CutOptions::reuse_valid_uvs applied
  int added_edges = 0;            // cuts the atlas added to the source seams
  // Constraints (CutOptions::keep_seams, forbid_seams, keep_sharp_degrees,
  // keep_uv_seams): how many mesh edges were kept and forbidden, and the
  // forbidden edges the atlas still had to cut (input vertex id pairs like
  // seam_edges; empty unless a chart could not be flattened without them).
  size_t kept_edge_count = 0;
  size_t forbidden_edge_count = 0;
  std::vector<uint32_t> forced_edges;
  // CutOptions::candidates > 1: every candidate of every part that decoded
  // them, by part then candidate (parts above max_patch_tris decode one).
  std::vector<CandidateScore> candidates;
  int components = 0;             // edge-connected parts of the repaired mesh
  RepairSummary repairs;
  Metrics metrics;
  double seconds = 0;             // wall time of the call

  size_t seam_edge_count() const { return seam_edges.size() / 2; }
};

// ─── the engine ────────────────────────────────────────────────────────────

struct EngineOptions {
  // Model weights file (.sgw). Default "" = the model embedded in seamgen.
  std::string weights_path;
  // Arithmetic of the per-part encoder's products. Default true: activations
  // rounded to bf16 times the bf16 weights, f32 sums (EncoderMath::kBF16):
  // on CPUs with AVX512-BF16 about 1.5x faster encoding, elsewhere about the
  // f32 speed, and the same seams with or without it (on CPUs with FMA: the
  // x86 AVX2 level and up). false: f32 products, the
  // reference numerics (the trainer's sampler gives the same seams); on the
  // 300 evaluation parts the two score the same against the artists' seams
  // (bench/encoder_math_quality.py) and 94% of them get identical seams.
  // With a weights file of f32 matrices, true also rounds those weights to
  // bf16 for the encoder's products (the embedded model's are bf16 already).
  bool bf16_encoder = true;
};

class FileCut;
class GltfCut;

class SEAMGEN_API Engine {
 public:
  // Loads the model (the embedded default loads once per process). Errors:
  // kIo (missing/unreadable file), kFormat (not a seamgen weights file, or a
  // tensor with the wrong shape). *out is set only on success.
  static Error create(const EngineOptions& options, std::unique_ptr<Engine>* out);

  // Seams + atlas for `mesh`. *result is written only on success.
  Error cut(const MeshInput& mesh, const CutOptions& options, CutResult* result) const;

  // One line: the model's source and architecture.
  std::string model_summary() const;

  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  struct Impl;

 private:
  friend class FileCut;  // seamgen_io.h: files cut with this engine's model
  friend class GltfCut;
  explicit Engine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// cut() with an Engine on the embedded default model, created once.
SEAMGEN_API Error cut(const MeshInput& mesh, const CutOptions& options, CutResult* result);

// "0.1.0"
SEAMGEN_API const char* version();

// The file the embedded default model was made from, relative to the seamgen
// source tree, e.g. "models/default.sgw".
SEAMGEN_API const char* default_model_name();

// The run of the embedded default model's bytes that an Engine on it reads
// with the default options (bf16 encoder) on this CPU (the weights file and
// the packed layouts that CPU reads), in the read-only data of the library
// (of the program, where it is linked in statically); {nullptr, 0} where the
// build did not mark one. A program that starts,
// cuts one mesh and exits may put them on huge pages first (the seamgen CLI
// does).
struct ByteRange {
  const void* data = nullptr;
  size_t size = 0;
};
SEAMGEN_API ByteRange default_model_read_bytes();

}  // namespace seamgen::api
