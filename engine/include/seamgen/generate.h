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
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "seamgen/mesh.h"
#include "seamgen/model.h"
#include "seamgen/seams.h"

namespace seamgen {

struct GenerateOptions {
  uint64_t seed = 0;          // base seed; see component_seed()
  double temperature = 0.1;   // sampling temperature (> 0); ignored when greedy
  bool greedy = false;        // argmax decoding, no random draws
  int threads = 0;            // worker threads over components; 0 = all cores, 1 = serial
  int t_max = 0;              // token cap per part; 0 = the model's (400)
};

// The seed of component c (see the header comment).
uint64_t component_seed(uint64_t seed, int component);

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

struct PartSeams {
  int component = 0;             // connected_components() id
  int n_vertices = 0, n_tris = 0;
  uint64_t seed = 0;             // component_seed(options.seed, component)
  std::vector<int> tokens;       // generated tokens, part-local vertex ids (v + 2)
  std::vector<Chain> chains;     // in Mesh vertex ids
  int steps = 0;                 // decoder steps (= tokens.size())
  bool hit_t_max = false;        // stopped at t_max without [EOS]
  double encode_ms = 0, decode_ms = 0;
};

struct GenerateStats {
  int components = 0;
  int steps = 0;                 // over all parts
  int hit_t_max = 0;             // parts that hit t_max
  double encode_ms = 0, decode_ms = 0;  // summed over parts (CPU time across threads)
  double wall_ms = 0;            // whole call
  int threads = 0;               // worker threads used
};

struct GenerateResult {
  std::vector<PartSeams> parts;  // by component id
  GenerateStats stats;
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
