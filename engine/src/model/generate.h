// seamgen — learned seams for a whole mesh: every connected component (part)
// is normalised, encoded and decoded on its own by the model (model.h), in
// parallel, and the chains come back in the Mesh's vertex ids.
//
//   auto model = seamgen::Model::default_model();
//   seamgen::GenerateResult r = seamgen::generate_seams(*model, mesh, {});
//   for (const seamgen::Chain& c : r.chains()) ...
//
// Determinism: the result depends on the model, the mesh and the options'
// seed / temperature / greedy / t_max only, never on `threads`. Component c
// (numbered as connected_components() numbers them) uses
//     seed_c = seed + c * 0x9E3779B97F4A7C15   (mod 2^64)
// both for its surface points (PCG32 stream 0x5EED) and for its token draws
// (PCG32 stream 0xDEC0DE); component 0 of a one-part mesh therefore uses
// `seed` itself, exactly as the reference sampler (trainer/sampler.py) does.
//
// Parts far above the training size (MeshTailor §4.5, "divide-and-conquer
// decoding for dense meshes"): a component with more than max_patch_tris
// triangles is divided into patches of at most that many (divide_part: the
// largest patch is cut in two by the cheapest plane cut across one of its
// principal axes, as the paper's canonical order cuts the largest patch by
// its most balanced loop), every patch is decoded on its own, in parallel with
// the other patches and parts, with patch_seed(seed_c, p), and the patch
// boundaries start out as seams, as the paper's dividing loops are. A
// boundary piece is then kept only where it is needed (merge_patch_seams):
// two charts are joined across it when the union is no less a disk than the
// two were and stays nearly developable. The model's own seams are always kept.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "model/model.h"
#include "seams/seams.h"

namespace seamgen {

struct GenerateOptions {
  uint64_t seed = 0;          // base seed; see component_seed()
  double temperature = kDefaultTemperature;  // sampling temperature (> 0); ignored when greedy
  bool greedy = false;        // argmax decoding, no random draws
  int threads = 0;            // worker threads over components and patches; 0 = all cores, 1 = serial
  int t_max = 0;              // token cap per part; 0 = the model's (400)
  // Components with more triangles than this are divided into patches of at
  // most this many, each decoded on its own (see the header comment).
  // Default 2000, the training bound; 0 = never divide (decode every part whole).
  int max_patch_tris = 2000;
  // A patch-boundary piece between two charts is removed only while the joined
  // chart's integrated |Gaussian curvature| (sum of |angle deficit| over its
  // interior vertices) stays at or below this. Default pi (a quarter sphere);
  // 0 joins only developable charts; negative keeps every patch boundary.
  double max_chart_curvature = 3.14159265358979323846;
  // User constraints, Mesh edge ids (any order; both optional; an edge in
  // both is an error). keep_edges: seams of the result; on every part (or
  // patch) they are decoded first as a forced prefix, in ChainingSeams
  // order, and the model continues after them as after any chain of its own
  // (it may extend the last one, start another or stop; a part whose kept seams
  // fill its token budget gets no model step: hit_t_max). forbid_edges:
  // masked out of the model's choices. The patch boundaries of a divided
  // part may still be forbidden edges (the caller decides what to do).
  std::vector<int> keep_edges;
  std::vector<int> forbid_edges;
  // Called after each decoded part or patch with the share of triangles
  // done (0..1], from worker threads but never two at once. Returning false
  // cancels: parts not yet started are skipped and the result says
  // `cancelled` (its seams are then incomplete).
  std::function<bool(double done)> progress;
  // Best of K (1 = off, the default): every whole part (a divided one
  // decodes one sequence per patch) decodes `candidates` sampled sequences
  // side by side (Session::decode_lanes: one pass over the decoder weights
  // per step for all of them; samples that agree so far are one row),
  // candidate j with candidate_seed(part seed, j)
  // for its token draws (the surface points stay the part's), so candidate 0
  // is what candidates = 1 gives. Each candidate's chains (part vertex ids)
  // go to `score`, which returns its criteria, lower is better in each
  // (e.g. distortion, charts, seam length; it must depend on its arguments
  // only: candidates with the same tokens are scored once); the candidate with the lowest
  // sum of ranks over the criteria (ties share their mean rank) is kept,
  // the lower j on a tie. Needs greedy = false, a score, and at most
  // kMaxCandidates. Called from worker threads, for parts in parallel.
  int candidates = 1;
  std::function<std::vector<double>(const Mesh& part, const std::vector<Chain>& chains)> score;
};

inline constexpr int kMaxCandidates = 16;

// The token-draw seed of candidate j of a part whose seed is s:
//     s + j * 0xBF58476D1CE4E5B9   (mod 2^64); candidate 0 uses s.
uint64_t candidate_seed(uint64_t part_seed, int j);

// The seed of component c (see the header comment).
uint64_t component_seed(uint64_t seed, int component);
// The seed of patch p of a divided component whose seed is component_seed:
//     component_seed + (p + 1) * 0xD1B54A32D192ED03   (mod 2^64)
uint64_t patch_seed(uint64_t component_seed, int patch);

// Divides one connected part into edge-connected patches of at most max_tris
// triangles: while a patch is too large, it is cut in two by the cheapest of
// the plane cuts across its three principal axes (centroid order) that leave
// 30..70% of its triangles on each side, where an edge costs its length and a
// sharp edge (dihedral 90 deg or more) a fifth of it; pieces a cut leaves
// disconnected become patches of their own (slivers under 5% rejoin the other
// side). Patches are numbered depth-first, the lower side first. Geometry and
// triangle order only; no threads, no randomness. Returns the patch id per
// triangle and sets *n_patches. max_tris <= 0 or a part within it: one patch.
std::vector<int> divide_part(const Mesh& part, int max_tris, int* n_patches);

// Seams of a divided part (part edge ids, sorted): the model's seams
// (model_seams, part edge ids) plus the patch-boundary edges that are still
// needed. Charts are the triangles joined across edges that are neither; two
// charts that meet along patch-boundary edges that are not model seams are
// joined along the longest connected run of them when the joined chart's
// Euler characteristic is at least the sum of theirs minus one (two disks
// stay one disk, no handle or hole is made) and its integrated |Gaussian
// curvature| is at most max_curvature; cheapest joins first, in passes,
// until none is left. Mesh-boundary edges are never seams.
std::vector<int> merge_patch_seams(const Mesh& part, const std::vector<int>& patch_of_tri,
                                   const std::vector<int>& model_seams, double max_curvature);

// Model inputs of one part (a single connected component): positions centred
// on the bounding box with the longest side spanning [-1, 1] (as trainer/
// dataset.py normalize_unit_box and `seamgen dataset`), unit area-weighted
// vertex normals, the 1-ring CSR and n_points surface points of the
// normalised part (sample_surface with point_seed).
struct PartFeatures {
  std::vector<float> positions;   // [N, 3]
  std::vector<float> normals;     // [N, 3]
  std::vector<int> ring_offsets;  // [N + 1]
  std::vector<int> ring;
  std::vector<float> points;      // [n_points, 6]
  std::vector<int> faces;         // [F, 3]: the part's triangles (models with cues use them)
  PartInput input() const;        // views into this object
};
PartFeatures part_features(const Mesh& part, int n_points, uint64_t point_seed);

// Chains (vertex lists, part-local ids) from a token sequence: split at
// [EOC]/[EOS]; chains with fewer than two vertices are dropped; a chain whose
// last vertex equals its first is a loop (trainer/sampler.py tokens_to_chains).
std::vector<Chain> chains_from_tokens(const std::vector<int>& tokens);

// One patch of a divided part.
struct PatchSeams {
  int n_vertices = 0, n_tris = 0; // patch mesh (a vertex where the patch touches itself is split)
  uint64_t seed = 0;              // patch_seed(part seed, patch)
  int steps = 0;
  bool hit_t_max = false;
  int seam_edges = 0;             // edges of the model's chains on this patch
};

struct PartSeams {
  int component = 0;             // connected_components() id
  int n_vertices = 0, n_tris = 0;
  uint64_t seed = 0;             // component_seed(options.seed, component)
  // Generated tokens, part-local vertex ids (v + 2), the kept seams' prefix
  // included; empty when divided or when the part has no interior edge (it
  // is not decoded: there is nothing to cut).
  std::vector<int> tokens;
  std::vector<Chain> chains;     // in Mesh vertex ids
  int steps = 0;                 // decoder steps (= tokens.size(); summed over patches when divided)
  int64_t decode_rows = 0;       // rows the decoder forwarded (= steps for one sequence; up to
                                 // K x the steps for best of K, less where the samples agree)
  bool hit_t_max = false;        // stopped at t_max without [EOS] (any patch)
  double encode_ms = 0, decode_ms = 0;
  double score_ms = 0;           // GenerateOptions::score over the candidates
  // Divided parts only (n_tris > max_patch_tris), else empty / 0:
  std::vector<PatchSeams> patches;  // by patch id (divide_part numbering)
  int patch_boundary_edges = 0;     // edges between two patches
  int kept_boundary_edges = 0;      // of those, seams of the result (neither model nor kept seams)
  double divide_ms = 0, merge_ms = 0;
  // GenerateOptions::candidates > 1 on a whole part: every candidate (by
  // j), and the one kept (its tokens and chains are the part's).
  struct Candidate {
    uint64_t seed = 0;            // candidate_seed(seed, j)
    int steps = 0;
    bool hit_t_max = false;
    int seam_edges = 0;           // edges of its chains
    std::vector<double> criteria; // GenerateOptions::score's
    double rank_sum = 0;
  };
  std::vector<Candidate> candidates;
  int chosen = 0;
};

struct GenerateStats {
  int components = 0;
  int divided = 0;               // components decoded in patches
  int patches = 0;               // patches over all divided components
  int steps = 0;                 // over all parts
  int64_t decode_rows = 0;       // over all parts (PartSeams::decode_rows)
  int hit_t_max = 0;             // parts that hit t_max
  double encode_ms = 0, decode_ms = 0;  // summed over parts (CPU time across threads)
  double score_ms = 0;           // GenerateOptions::score, summed over parts
  double wall_ms = 0;            // whole call
  int threads = 0;               // worker threads used
};

struct GenerateResult {
  std::vector<PartSeams> parts;  // by component id
  GenerateStats stats;
  bool cancelled = false;        // GenerateOptions::progress returned false
  std::vector<Chain> chains() const;  // every part's chains, in component order
};

// Decodes every connected component of `mesh` with `model`. Throws Error
// (kInvalidArgument) on bad options.
GenerateResult generate_seams(const Model& model, const Mesh& mesh, const GenerateOptions& options = {});

// For the CLI: the chains of generate_seams with the model at
// `weights_path_or_empty` ("" = the embedded default model; a loaded file is
// cached for the process, keyed by path).
std::vector<Chain> model_seams(const Mesh& mesh, const std::string& weights_path_or_empty,
                               const GenerateOptions& options = {});

}  // namespace seamgen
