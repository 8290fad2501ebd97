// seamgen — the learned seam model: an immutable Model and a per-part Session.
//
// The C++ mirror of trainer/model.py (SeamModel), op for op; the decoding
// rules (masks, PCG32, draw rule) are trainer/SAMPLING.md.
//
//   Model   weights + config, loaded once from a weights file (or the embedded
//           default), every tensor shape-checked against the config in the
//           file's metadata. Const after load; one Model serves any number of
//           threads.
//   Session everything one part needs while it is decoded: the encoder
//           outputs, the cross-attention K/V of the shape tokens, the pointer
//           keys W·e_u, the RoPE table, the KV cache, the decode mask and every
//           scratch buffer. One Session per thread; encode() sizes it for a
//           part (it allocates only when the part is larger than any before),
//           forward()/decode() never allocate.
//
//   Session s(model);
//   s.encode(part);                      // once per part
//   DecodeResult r = s.decode(options);  // tokens: [EOC]=0, [EOS]=1, v -> v+2
//
// No Highway, TBB or weights-format type appears here.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "model/decode_mask.h"
#include "model/sampler.h"

namespace seamgen {

namespace kernels {
class PackedMatrix;  // seamgen/kernels/kernels.h
}  // namespace kernels

// Hyper-parameters, read from the weights file's metadata (trainer/export.py).
struct ModelConfig {
  int d = 0;                  // model.d: width of vertex tokens, shape tokens, decoder
  int n_heads = 0;            // model.n_heads
  int d_head = 0;             // d / n_heads
  int ffn_mult = 0;           // model.ffn_mult: FFN hidden = ffn_mult * d
  float ln_eps = 1e-5f;       // model.ln_eps
  int fourier_v = 0;          // vertex.fourier_rows: F_v (features 2 F_v + 6)
  // Crease features of each vertex after its Fourier features (trainer/cues.py
  // vertex_cue_features; SAMPLING.md "Vertex crease features"): vertex.cues
  // = 1 widens vert_mlp1's input by kVertexCueFeatures. 0 or absent: none.
  int vert_cues = 0;          // vertex.cues: 0 or 1
  int d_p = 0;                // vertex.d_p
  std::vector<int> sage_widths;  // vertex.sage_widths
  int n_vx_layers = 0;        // fusion.layers: shape -> vertex cross blocks
  int n_points = 0;           // shape.n_points: surface points per part
  int fourier_p = 0;          // shape.fourier_rows
  int n_latents = 0;          // shape.latents: shape tokens M
  int n_pt_self_layers = 0;   // shape.self_layers
  int n_dec_layers = 0;       // decoder.layers
  double rope_base = 10000.0; // decoder.rope_theta (rotate-half, global step index)
  int chain_pos_max = 0;      // decoder.chain_pos_max: chain positions clamped below it
  int t_max = 400;            // decoding.t_max
  // Geometric cue bonus on the pointer logits (trainer/cues.py; SAMPLING.md
  // "Cue features"): pointer.cues = 1 adds <A q + a, W2 silu(W1 f_u + b1) + b2>
  // to the logit of every allowed candidate u. 0 (or the key absent): the v1
  // pointer.
  int cues = 0;               // pointer.cues: 0 or 1
  int cue_features = 0;       // pointer.cue_features: 16 (when cues = 1)
  int cue_hidden = 0;         // pointer.cue_hidden: rows of cue_mlp1
  int cue_dim = 0;            // pointer.cue_dim: rows of cue_mlp2 and cue_q
  // Grouped stop decision (SAMPLING.md "Grouped stop decision"): [EOC] and
  // [EOS] compete with the group of all allowed vertices, with log-odds
  // shifts eoc_bias / eos_bias. 0 (or the key absent): plain decoding.
  int group_stop = 0;         // decoding.group_stop: 0 or 1
  double eoc_bias = 0.0;      // decoding.eoc_bias
  double eos_bias = 0.0;      // decoding.eos_bias
};

// Number of cue features per candidate (trainer/cues.py N_CUE_FEATURES).
inline constexpr int kCueFeatures = 16;
// Number of crease features per vertex (trainer/cues.py N_VERT_CUES).
inline constexpr int kVertexCueFeatures = 4;

// A Linear layer y = W x + b with W [out, in] row-major, stored either as f32
// or as bf16 (bits); exactly one of w32 / w16 is set. b may be null.
// `packed` is the same matrix repacked at load for the packed GEMV/GEMM
// kernels (same element type; owned by the Model).
struct Linear {
  const float* w32 = nullptr;
  const uint16_t* w16 = nullptr;
  const float* b = nullptr;
  const kernels::PackedMatrix* packed = nullptr;
  int out = 0, in = 0;
};

struct LayerNormW {
  const float* gamma = nullptr;  // [n]
  const float* beta = nullptr;   // [n]
};

// x <- x + Attn(LN(x), ...); x <- x + FFN(LN(x)). For cross blocks ln_kv
// normalises the memory and q / kv are the [d,d] and [2d,d] (rows K, V)
// projections; for self blocks qkv is [3d, d] (rows Q, K, V).
struct AttnBlockW {
  LayerNormW ln_q, ln_kv;  // cross: ln_q, ln_kv; self: ln_q only (ln_attn)
  Linear q, kv, qkv, out;
  LayerNormW ln_ffn;
  Linear fc1, fc2;
};

struct SageLayerW {
  Linear w_self;   // [w_out, w_in] with the layer's bias
  Linear w_neigh;  // [w_out, w_in], no bias
  LayerNormW ln;   // [w_out]
};

struct DecoderLayerW {
  LayerNormW ln_self;
  Linear qkv;          // [3d, d], rows Q, K, V
  Linear self_out;     // [d, d]
  LayerNormW ln_cross_q, ln_cross_z;
  Linear cross_q;      // [d, d]
  Linear cross_kv;     // [2d, d], rows K, V
  Linear cross_out;    // [d, d]
  LayerNormW ln_ffn;
  Linear fc1, fc2;     // [ffn_mult d, d], [d, ffn_mult d]
};

// Every tensor of SeamModel (names as in trainer/model.py's state dict).
struct ModelWeights {
  // vertex stream
  const float* vert_fourier_B = nullptr;  // [F_v, 6], 2 pi folded in
  Linear vert_mlp1, vert_mlp2;            // [d_p, 2F_v+6], [d_p, d_p]
  std::vector<SageLayerW> sage;
  Linear fuse;                            // [d, w_last + d_p]
  // shape stream
  const float* point_fourier_B = nullptr; // [F_p, 6]
  Linear point_in;                        // [d, 2F_p+6]
  const float* latents = nullptr;         // [M, d]
  AttnBlockW pt_cross;
  std::vector<AttnBlockW> pt_self;
  LayerNormW pt_ln_out;
  // fusion
  std::vector<AttnBlockW> vx;
  LayerNormW vert_ln_out;
  // decoder
  const float* special = nullptr;         // [2, d]: e_EOC, e_EOS
  const float* start = nullptr;           // [d]
  const float* chain_pos = nullptr;       // [chain_pos_max, d]
  std::vector<DecoderLayerW> dec;
  LayerNormW dec_ln_out;
  Linear pointer;                         // [d, d], no bias
  // cue bonus (cues = 1 only; otherwise out = in = 0 and no pointers)
  Linear cue_mlp1;                        // [cue_hidden, 16]
  Linear cue_mlp2;                        // [cue_dim, cue_hidden]
  Linear cue_q;                           // [cue_dim, d]
};

// How the Model stores its weight matrices (2-D *.weight tensors).
enum class MatrixType {
  kAsStored,  // as in the file (f32 or bf16), zero-copy
  kF32,       // widened to f32 where the file has bf16
  kBF16,      // rounded to bf16 (nearest even) where the file has f32
};

// Arithmetic of the per-part encoder's GEMMs (Session::encode: vertex MLP,
// GraphSAGE, fusion, Perceiver, FFNs, the folded attention products, pointer
// keys). Decoder steps are f32 either way. ModelOptions defaults to kF32, the
// reference; seamgen's CLI and api::Engine default to kBF16.
enum class EncoderMath {
  kF32,   // f32 products (the reference numerics up to summation order)
  kBF16,  // activations rounded to bf16 times bf16 weights, f32 sums
          // (kernels::gemm with Products::kBF16: AVX512-BF16 vdpbf16ps
          // where the CPU has it, ~1.7x the f32 GEMM rate; elsewhere the
          // same bits from f32 FMAs, at about the f32 rate for bf16 weights)
};

struct ModelOptions {
  MatrixType matrices = MatrixType::kAsStored;
  bool verify_checksum = true;
  EncoderMath encoder_math = EncoderMath::kF32;
  // from_bytes: use the bytes in place, not a copy (they must outlive the
  // Model unchanged: the embedded default model).
  bool borrow_bytes = false;
  // Linear weights packed at build time (seamgen/prepacked.h), used in place
  // where they match (same weights file, tensor and shape); they must
  // outlive the Model. Default empty: everything is packed on first use.
  std::span<const uint8_t> prepacked;
  // The folded attention weights made at build time (seamgen_prefold, the
  // same sidecar format), used in place when every entry matches; they must
  // outlive the Model. Default empty: folded on first use.
  std::span<const uint8_t> prefolded;
};

struct FoldedWeights;  // model/folded_weights.h

class Model {
 public:
  // Loads and shape-checks a weights file. Throws seamgen::Error (kIo,
  // kFormat) with a message naming the file and the tensor, e.g.
  // "model.sgw: tensor dec.1.self_attn.qkv.weight has shape [96,32], expected [192,32]".
  static std::shared_ptr<const Model> load(const std::string& path, const ModelOptions& options = {});
  // The same from a file image in memory (copied).
  static std::shared_ptr<const Model> from_bytes(const void* bytes, size_t size,
                                                 const ModelOptions& options = {},
                                                 const std::string& label = "<memory>");
  // The model embedded at build time (default_model_bytes()), loaded once
  // per encoder math.
  static std::shared_ptr<const Model> default_model(EncoderMath math = EncoderMath::kF32);

  const ModelConfig& config() const { return cfg_; }
  const ModelWeights& weights() const { return w_; }
  bool has_bf16_matrices() const { return bf16_matrices_ > 0; }
  EncoderMath encoder_math() const { return encoder_math_; }
  size_t parameter_count() const { return n_params_; }
  const std::string& label() const { return label_; }
  // Unique per Model object in this process (never reused), so caches of
  // Sessions can tell models apart even when one is freed and another is
  // allocated at the same address.
  uint64_t instance_id() const { return instance_id_; }
  std::string summary() const;  // one line: architecture, d, layers, dtype, parameters
  // Constants derived from the weights (folded attention, transposed
  // matrices), built on first use, once, and shared by every Session.
  const FoldedWeights& folded() const;
  uint32_t file_checksum() const;  // the weights file's header checksum

  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  struct Storage;  // implementation detail (model.cc): the mapped file + converted tensors

 private:
  Model();
  void bind(const ModelOptions& options);
  ModelConfig cfg_;
  ModelWeights w_;
  std::unique_ptr<Storage> storage_;  // the mapped file + converted tensors
  size_t bf16_matrices_ = 0;
  EncoderMath encoder_math_ = EncoderMath::kF32;
  size_t n_params_ = 0;
  std::string label_;
  uint64_t instance_id_ = 0;
  mutable std::once_flag folded_once_;
  mutable std::unique_ptr<FoldedWeights> folded_;
  std::span<const uint8_t> prefolded_;
};

// The weights file embedded in the library at build time: models/default.sgw
// if it existed at configure time, else tests/data/golden/model.sgw (the tiny
// parity model). default_model_source() names which.
std::span<const uint8_t> default_model_bytes();
// Its prepacked Linear weights (seamgen/prepacked.h), made by the build.
std::span<const uint8_t> default_model_packed_bytes();
// The part of those a process reads with the default settings on this CPU
// (the entries prepacked.h marks for it, which the build puts together),
// from the start of the weights file where that lies just before them (the
// build puts it there; a cut reads it too): where a program may keep them
// resident. Empty when none are marked.
std::span<const uint8_t> default_model_read_bytes();
// Its folded attention weights made by the build (seamgen_prefold): linked
// into the CLI and libseamgen (engine/CMakeLists.txt, seamgen_default_folds),
// empty where they are not (the build tool itself, most tests).
std::span<const uint8_t> default_model_folded_bytes();
const char* default_model_source();
// "embedded: " + default_model_source(): how the embedded model is named to
// users (Model::label(), Engine summaries).
std::string default_model_label();

// One part, already normalised (positions centred on the bounding box,
// longest side spanning [-1, 1]; unit area-weighted vertex normals) with its
// surface points. See part_input_from_mesh() in generate.h.
struct PartInput {
  int n_vertices = 0;
  const float* positions = nullptr;   // [N, 3]
  const float* normals = nullptr;     // [N, 3]
  const int* ring_offsets = nullptr;  // [N + 1], CSR 1-ring
  const int* ring = nullptr;          // [ring_offsets[N]]
  const float* points = nullptr;      // [n_points, 6]: position, normal
  int n_points = 0;                   // must equal config().n_points
  // Triangles [n_faces, 3] (vertex ids), as the part's faces. Needed by a
  // model with cues or vertex crease features (the static cue tables:
  // dihedral angles, convexity, boundary edges); ignored otherwise, and may
  // then be null.
  const int* faces = nullptr;
  int n_faces = 0;
};

// The sampling temperature every decoding entry point defaults to (the
// paper's 0.1): DecodeOptions, GenerateOptions, and through them the API's
// CutOptions and the CLI (tests/api checks the public default equals it).
inline constexpr double kDefaultTemperature = 0.1;

struct DecodeOptions {
  uint64_t seed = 0;          // PCG32(seed, stream 0xDEC0DE)
  double temperature = kDefaultTemperature;  // > 0; ignored when greedy (double, as the reference)
  bool greedy = false;        // argmax (first maximum), no RNG draws
  int t_max = 0;              // 0: the model's decoding.t_max (400)
  // User constraints (part-local vertex ids), both optional:
  // forced_prefix: tokens emitted as given before the model samples (kept
  // seams as ChainingSeams chains joined by [EOC], no [EOS]); each must be
  // allowed by the mask when it comes (Error(kInvalidArgument) otherwise), and
  // it must be shorter than t_max. The model then continues around them.
  // forbidden: undirected edges the model may never emit (masked out as if
  // already emitted, so a vertex whose only free edges are forbidden is no
  // chain start); pairs that are not 1-ring edges are ignored.
  std::span<const int> forced_prefix;
  std::span<const std::array<int, 2>> forbidden;
};

struct DecodeResult {
  std::vector<int> tokens;    // emitted tokens (start token not included)
  bool hit_t_max = false;     // stopped at t_max without [EOS]
};

// Observer for parity tests: called with each stage's output (row-major
// rows x cols floats) under the names trainer/golden.py uses ("p", "sage.0",
// "Z", "vx.0", "cand", "keys", per step "dec.0", "q", ...). Never set in
// production; costs one branch per stage when unset.
using TraceFn = std::function<void(std::string_view name, const float* data, size_t rows, size_t cols)>;

class Session {
 public:
  // t_max: capacity of the KV cache (0: the model's t_max). lanes: how many
  // sequences of one encoded part can be decoded side by side (each its own
  // KV cache; decode_lanes, forward_rows).
  // The Session keeps a reference to `model`, which must outlive it.
  explicit Session(const Model& model, int t_max = 0, int lanes = 1);
  const Model& model() const { return model_; }
  int t_capacity() const { return t_cap_; }
  int lanes() const { return lanes_; }
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Per-part work, once: vertex features, GraphSAGE, point encoder, shape ->
  // vertex fusion, candidate embeddings and pointer keys, every decoder
  // layer's cross-attention K/V; resets the decode state. Throws
  // Error(kInvalidArgument) on inconsistent input.
  void encode(const PartInput& part);

  // One decoder token at global step `pos` (0 = the start token): `token` is
  // the candidate id of the input (-1 = start), `chain_pos` its chain-local
  // position (-1 = none: start token or [EOC]). Writes K/V into the cache slot
  // `pos` and attends to slots 0..pos. Returns q_t [d] (valid until the next
  // call). No allocation.
  const float* forward(int token, int chain_pos, int pos);

  // forward() for m sequences side by side at the same step `pos`: row i is
  // the input (tokens[i], chain_pos[i]) of the sequence in lane lanes[i] (<
  // lanes(), each at most once), whose KV cache slot `pos` it writes. One
  // pass over the decoder weights for all rows (kernels::gemv_rows); row i's
  // numbers are those forward() gives that sequence alone, bit for bit.
  // Returns q [m, d] (valid until the next call). No allocation.
  const float* forward_rows(const int* tokens, const int* chain_pos, const int* lanes, size_t m, int pos);

  // The full sampling loop of trainer/sampler.py::generate.
  DecodeResult decode(const DecodeOptions& options);
  // options.size() <= lanes() sequences of the encoded part decoded side by
  // side (forward_rows), each with its own options (seed, constraints, ...),
  // mask, cue state and RNG; sequence j's result equals decode(options[j]).
  // A sequence leaves the batch at its [EOS] or t_max. Sequences whose
  // tokens so far are the same (and whose options differ only in the seed)
  // are forwarded once, as one row, until their draws differ. The public
  // mask_* state afterwards is sequence 0's.
  std::vector<DecodeResult> decode_lanes(std::span<const DecodeOptions> options);
  // Rows the last decode/decode_lanes forwarded, summed over its steps (the
  // decoder's work: one sequence's steps up to K times that).
  int64_t decode_rows() const { return decode_rows_; }

  // Pointer logits <q, K_u> for the given candidate ids (gather-dot).
  void logits(const float* q, const uint32_t* ids, float* out, size_t n) const;

  // The logits the sampler draws from: <q, K_u> plus, for a model with cues,
  // the cue bonus of each candidate. `ids` must be the current allowed list
  // (mask_allowed(), before mask_push), since the cue features depend on the
  // mask and cue state. No allocation.
  void step_logits(const float* q, std::span<const uint32_t> ids, float* out);

  // Cue models only (config().cues = 1; Error(kInvalidArgument) otherwise):
  // the 16 cue features [ids.size(), 16] of the allowed list `ids` under the
  // current state (trainer/cues.py CueState.features), and the bonus
  // <A q + a, g(f_u)> of each (float32). No allocation.
  void cue_features(std::span<const uint32_t> ids, float* out);
  void cue_bonus(const float* q, std::span<const uint32_t> ids, float* out);

  // Decode-mask state machine (trainer/masks.py MaskState): at a chain start
  // [EOS] + every vertex with an un-emitted edge; after a vertex c its 1-ring
  // minus the previous vertex and minus emitted edges, plus [EOC] and [EOS]
  // unless c is the chain's first vertex. mask_push also advances the cue
  // state of a cue model (remaining sharp work, visited vertices).
  void mask_reset();
  // Allowed candidate ids, ascending; returns their count (<= N + 2). The
  // span stays valid until the next mask call.
  std::span<const uint32_t> mask_allowed();
  void mask_push(int token);
  // Marks undirected edges (vertex pairs) as emitted without emitting them
  // (DecodeOptions::forbidden); pairs that are no 1-ring edge are ignored.
  // A cue model also takes their sharp work out of what is left to cut.
  void mask_forbid(std::span<const std::array<int, 2>> edges);
  int mask_chain_pos() const { return mask_.chain_pos(); }

  int n_vertices() const { return n_; }
  // Encoder outputs of the current part.
  std::span<const float> candidates() const;  // [N + 2, d]
  std::span<const float> keys() const;        // [N + 2, d]
  std::span<const float> shape_tokens() const;  // Z [M, d]

  void set_trace(TraceFn fn) { trace_ = std::move(fn); }

 private:
  struct Buffers;
  struct Cues;  // model_cues.cc: static cue tables + per-step cue state
  // encode()'s stages, named as in trainer/model.py, and their blocks.
  void encode_vertices(const PartInput& part);
  void encode_shape(const PartInput& part);
  void fuse_shape_into_vertices();
  void pointer_keys();
  void prepare_decoder();
  void cross_block(const AttnBlockW& W, float* x, size_t m, const float* mem, size_t n_mem);
  void ffn_block(const AttnBlockW& W, float* x, size_t m);
  void folded_point_block(float* x);
  void folded_cross_block(size_t l, float* x, size_t m);
  void enc_linear(const Linear& L, const float* X, float* Y, size_t m) const;
  // step_logits / mask_forbid / mask_push on a given mask and cue state
  // (the Session's own, or one decode_lanes sequence's).
  void logits_in(const DecodeMask& mask, Cues* cues, const float* q, std::span<const uint32_t> ids, float* out);
  void forbid_in(DecodeMask& mask, Cues* cues, std::span<const std::array<int, 2>> edges);
  void push_in(DecodeMask& mask, Cues* cues, int token);
  // KV cache slot `from`'s positions 0..pos into slot `to` (a group that
  // splits off in decode_lanes).
  void copy_lane_cache(int from, int to, int pos);
  void trace(std::string_view name, const float* data, size_t rows, size_t cols) const {
    if (trace_) trace_(name, data, rows, cols);
  }
  const Model& model_;
  const ModelConfig& cfg_;
  int t_cap_ = 0;
  int lanes_ = 1;
  int n_ = 0;
  int64_t decode_rows_ = 0;
  const FoldedWeights* fw_;  // model_.folded()
  std::unique_ptr<Buffers> b_;
  std::unique_ptr<Cues> cues_;  // null for a model without cues or vertex crease features
  TraceFn trace_;
  DecodeMask mask_;
};

}  // namespace seamgen
