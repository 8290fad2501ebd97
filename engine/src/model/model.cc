// Model loading: metadata -> ModelConfig, then every tensor of SeamModel
// bound and shape-checked against that config (trainer/model.py names).
#include <cmath>
#include <atomic>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "base/error.h"
#include "seamgen/kernels/kernels.h"
#include "model/folded_weights.h"
#include "model/model.h"
#include "seamgen/prepacked.h"
#include "seamgen/weights.h"

namespace seamgen {

namespace wf = seamgen::weights;

struct Model::Storage {
  std::optional<wf::WeightsFile> file;
  std::deque<std::vector<float>> f32;     // widened tensors
  std::deque<std::vector<uint16_t>> bf16; // rounded matrices
  std::deque<kernels::PackedMatrix> packed;  // every Linear weight, panel-packed
  std::set<std::string, std::less<>> used;
};

Model::Model() : storage_(std::make_unique<Storage>()) {
  static std::atomic<uint64_t> next_id{1};
  instance_id_ = next_id++;
}
Model::~Model() = default;

const FoldedWeights& Model::folded() const {
  std::call_once(folded_once_, [this] {
    if (!prefolded_.empty()) folded_ = fold_weights_prebuilt(*this, prefolded_);
    if (!folded_) folded_ = fold_weights(*this);
  });
  return *folded_;
}

uint32_t Model::file_checksum() const { return storage_->file->checksum(); }

namespace {

[[noreturn]] void fail(const std::string& label, const std::string& what) {
  throw Error(ErrorCode::kFormat, label + ": " + what);
}

int64_t meta_i64(const wf::WeightsFile& f, const std::string& label, const char* key) {
  auto r = f.metadata().get_i64(key);
  if (!r.ok()) fail(label, r.status().message());
  return *r;
}

double meta_f64(const wf::WeightsFile& f, const std::string& label, const char* key) {
  auto r = f.metadata().get_f64(key);
  if (!r.ok()) fail(label, r.status().message());
  return *r;
}

int meta_int(const wf::WeightsFile& f, const std::string& label, const char* key, int64_t lo,
             int64_t hi) {
  const int64_t v = meta_i64(f, label, key);
  if (v < lo || v > hi)
    fail(label, "metadata " + std::string(key) + " = " + std::to_string(v) + " is outside [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

// An optional 0/1 switch: absent = 0; any other value fails, naming what 0
// and 1 mean (`meaning`, e.g. "0: plain pointer, 1: cue bonus").
int meta_switch(const wf::WeightsFile& f, const std::string& label, const std::string& key,
                const std::string& meaning) {
  if (f.metadata().find(key) == nullptr) return 0;
  const int64_t v = meta_i64(f, label, key.c_str());
  if (v != 0 && v != 1)
    fail(label, "metadata " + key + " = " + std::to_string(v) + " is not supported (" + meaning + ")");
  return static_cast<int>(v);
}

// A feature count the engine computes itself: the file's `key` must equal it.
void meta_count(const wf::WeightsFile& f, const std::string& label, const std::string& key, int64_t want,
                const std::string& what) {
  const int64_t nf = meta_i64(f, label, key.c_str());
  if (nf != want)
    fail(label, "metadata " + key + " = " + std::to_string(nf) + ", this engine computes " +
                    std::to_string(want) + " " + what + " (trainer/cues.py)");
}

ModelConfig read_config(const wf::WeightsFile& f, const std::string& label) {
  auto arch = f.metadata().get_string("general.architecture");
  if (!arch.ok()) fail(label, arch.status().message());
  if (*arch != "seamgen-meshtailor-v1")
    fail(label, "architecture \"" + *arch + "\" is not seamgen-meshtailor-v1 (not a seam model file?)");
  ModelConfig c;
  c.d = meta_int(f, label, "model.d", 2, 1 << 14);
  c.n_heads = meta_int(f, label, "model.n_heads", 1, 1024);
  if (c.d % c.n_heads != 0 || (c.d / c.n_heads) % 2 != 0)
    fail(label, "model.d = " + std::to_string(c.d) + " is not n_heads (" + std::to_string(c.n_heads) +
                    ") times an even head width");
  c.d_head = c.d / c.n_heads;
  c.ffn_mult = meta_int(f, label, "model.ffn_mult", 1, 64);
  c.ln_eps = static_cast<float>(meta_f64(f, label, "model.ln_eps"));
  c.fourier_v = meta_int(f, label, "vertex.fourier_rows", 0, 1 << 12);
  c.d_p = meta_int(f, label, "vertex.d_p", 1, 1 << 14);
  auto widths = f.metadata().get_i64_array("vertex.sage_widths");
  if (!widths.ok()) fail(label, widths.status().message());
  for (int64_t w : *widths) {
    if (w < 1 || w > (1 << 14)) fail(label, "metadata vertex.sage_widths holds " + std::to_string(w));
    c.sage_widths.push_back(static_cast<int>(w));
  }
  c.n_vx_layers = meta_int(f, label, "fusion.layers", 0, 64);
  c.n_points = meta_int(f, label, "shape.n_points", 1, 1 << 16);
  c.fourier_p = meta_int(f, label, "shape.fourier_rows", 0, 1 << 12);
  c.n_latents = meta_int(f, label, "shape.latents", 1, 4096);
  c.n_pt_self_layers = meta_int(f, label, "shape.self_layers", 0, 64);
  c.n_dec_layers = meta_int(f, label, "decoder.layers", 1, 64);
  c.rope_base = meta_f64(f, label, "decoder.rope_theta");
  c.chain_pos_max = meta_int(f, label, "decoder.chain_pos_max", 1, 1 << 16);
  c.t_max = meta_int(f, label, "decoding.t_max", 1, 1 << 16);
  if (auto layout = f.metadata().get_string("decoder.rope_layout"); layout.ok() && *layout != "rotate_half")
    fail(label, "decoder.rope_layout \"" + *layout + "\" is not supported (rotate_half only)");
  // Pointer cue bonus (trainer/cues.py): absent or 0 = the v1 pointer.
  c.cues = meta_switch(f, label, "pointer.cues", "0: plain pointer, 1: cue bonus of trainer/cues.py");
  // Vertex crease features (trainer/cues.py vertex_cue_features): absent or 0 = none.
  c.vert_cues = meta_switch(f, label, "vertex.cues",
                            "0: position and normal only, 1: crease features of trainer/cues.py");
  if (c.vert_cues)
    meta_count(f, label, "vertex.cue_features", kVertexCueFeatures, "vertex crease features");
  if (c.cues) {
    meta_count(f, label, "pointer.cue_features", kCueFeatures, "cue features");
    c.cue_features = kCueFeatures;
    c.cue_hidden = meta_int(f, label, "pointer.cue_hidden", 1, 1 << 12);
    c.cue_dim = meta_int(f, label, "pointer.cue_dim", 1, 1 << 12);
  }
  // Grouped stop decision (SAMPLING.md): absent or 0 = plain greedy / draw.
  c.group_stop = meta_switch(f, label, "decoding.group_stop", "0 or 1");
  if (f.metadata().find("decoding.group_stop") != nullptr) {
    if (f.metadata().find("decoding.eoc_bias") != nullptr) c.eoc_bias = meta_f64(f, label, "decoding.eoc_bias");
    if (f.metadata().find("decoding.eos_bias") != nullptr) c.eos_bias = meta_f64(f, label, "decoding.eos_bias");
    if (!std::isfinite(c.eoc_bias) || !std::isfinite(c.eos_bias))
      fail(label, "metadata decoding.eoc_bias / decoding.eos_bias must be finite");
  }
  return c;
}

// Binds tensors by name, checking dtype and shape; converts where needed.
class Binder {
 public:
  Binder(const wf::WeightsFile& f, Model::Storage& s, const std::string& label, MatrixType m,
         std::span<const uint8_t> prepacked)
      : f_(f), s_(s), label_(label), m_(m) {
    if (!prepacked.empty())
      for (const wf::PrepackedView& v : wf::parse_prepacked(prepacked.data(), prepacked.size(), f.checksum()))
        prepacked_[{v.name, v.layout}] = v;
  }

  const float* vec(const std::string& name, std::vector<int64_t> shape) {
    const wf::TensorView& t = check(name, shape);
    params_ += t.numel();
    if (t.dtype == wf::DType::f32) return static_cast<const float*>(t.data);
    auto& v = s_.f32.emplace_back(t.numel());
    auto st = wf::to_f32(t, v);
    if (!st.ok()) fail(label_, st.message());
    return v.data();
  }

  Linear lin(const std::string& prefix, int out, int in, bool bias = true) {
    Linear L;
    L.out = out;
    L.in = in;
    const std::string wname = prefix + ".weight";
    const wf::TensorView& t = check(wname, {out, in});
    params_ += t.numel();
    const bool stored_bf16 = t.dtype == wf::DType::bf16;
    const bool want_bf16 = m_ == MatrixType::kBF16 || (m_ == MatrixType::kAsStored && stored_bf16);
    if (want_bf16 && stored_bf16) {
      L.w16 = static_cast<const uint16_t*>(t.data);
    } else if (want_bf16) {
      auto& v = s_.bf16.emplace_back(t.numel());
      const float* src = static_cast<const float*>(t.data);
      for (size_t i = 0; i < v.size(); ++i) v[i] = wf::f32_to_bf16(src[i]);
      L.w16 = v.data();
    } else if (!stored_bf16) {
      L.w32 = static_cast<const float*>(t.data);
    } else {
      auto& v = s_.f32.emplace_back(t.numel());
      wf::bf16_to_f32(static_cast<const uint16_t*>(t.data), v.data(), v.size());
      L.w32 = v.data();
    }
    if (L.w16) ++bf16_;
    const size_t n = static_cast<size_t>(out), k = static_cast<size_t>(in);
    // Layouts packed at build time apply to the tensor as stored only.
    const bool as_stored = L.w16 ? L.w16 == t.data : L.w32 == t.data;
    auto pre = [&](uint32_t layout) -> const void* {
      if (!as_stored) return nullptr;
      const auto it = prepacked_.find({t.name, layout});
      if (it == prepacked_.end() || it->second.n != n || it->second.k != k) return nullptr;
      return it->second.data;
    };
    const auto* f32 = static_cast<const float*>(pre(0));
    L.packed = &s_.packed.emplace_back(
        L.w16 ? kernels::PackedMatrix::from_prepacked(reinterpret_cast<const kernels::bf16*>(L.w16), n, k, f32,
                                                      static_cast<const kernels::bf16*>(pre(1)),
                                                      static_cast<const kernels::bf16*>(pre(2)))
              : kernels::PackedMatrix::from_prepacked(L.w32, n, k, f32));
    if (bias) L.b = vec(prefix + ".bias", {out});
    return L;
  }

  LayerNormW ln(const std::string& prefix, int n) {
    return {vec(prefix + ".weight", {n}), vec(prefix + ".bias", {n})};
  }

  AttnBlockW cross_block(const std::string& p, const ModelConfig& c) {
    AttnBlockW b;
    b.ln_q = ln(p + ".ln_q", c.d);
    b.ln_kv = ln(p + ".ln_kv", c.d);
    b.q = lin(p + ".attn.q", c.d, c.d);
    b.kv = lin(p + ".attn.kv", 2 * c.d, c.d);
    b.out = lin(p + ".attn.out", c.d, c.d);
    b.ln_ffn = ln(p + ".ln_ffn", c.d);
    b.fc1 = lin(p + ".ffn.fc1", c.ffn_mult * c.d, c.d);
    b.fc2 = lin(p + ".ffn.fc2", c.d, c.ffn_mult * c.d);
    return b;
  }

  AttnBlockW self_block(const std::string& p, const ModelConfig& c) {
    AttnBlockW b;
    b.ln_q = ln(p + ".ln_attn", c.d);
    b.qkv = lin(p + ".attn.qkv", 3 * c.d, c.d);
    b.out = lin(p + ".attn.out", c.d, c.d);
    b.ln_ffn = ln(p + ".ln_ffn", c.d);
    b.fc1 = lin(p + ".ffn.fc1", c.ffn_mult * c.d, c.d);
    b.fc2 = lin(p + ".ffn.fc2", c.d, c.ffn_mult * c.d);
    return b;
  }

  // Every tensor of the file must have been bound: an extra one means the
  // metadata and the tensors disagree (e.g. more layers than decoder.layers).
  void check_all_used() const {
    for (const auto& t : f_.tensors())
      if (!s_.used.count(t.name))
        fail(label_, "tensor " + std::string(t.name) + " " + t.shape_string() +
                         " is not part of the model the metadata describes");
  }

  size_t params() const { return params_; }
  size_t bf16_count() const { return bf16_; }

 private:
  const wf::TensorView& check(const std::string& name, const std::vector<int64_t>& shape) {
    auto st = f_.expect(name, {wf::DType::f32, wf::DType::bf16}, shape);
    if (!st.ok()) fail(label_, st.message());
    s_.used.insert(name);
    return *f_.find_tensor(name);
  }
  const wf::WeightsFile& f_;
  Model::Storage& s_;
  const std::string& label_;
  MatrixType m_;
  size_t params_ = 0, bf16_ = 0;
  std::map<std::pair<std::string_view, uint32_t>, wf::PrepackedView> prepacked_;  // (tensor, layout)
};

}  // namespace

void Model::bind(const ModelOptions& options) {
  const wf::WeightsFile& f = *storage_->file;
  cfg_ = read_config(f, label_);
  const ModelConfig& c = cfg_;
  Binder B(f, *storage_, label_, options.matrices, options.prepacked);
  encoder_math_ = options.encoder_math;
  prefolded_ = options.prefolded;
  ModelWeights& w = w_;
  const int fv = 2 * c.fourier_v + 6, fp = 2 * c.fourier_p + 6;
  w.vert_fourier_B = B.vec("vert_fourier.B", {c.fourier_v, 6});
  w.vert_mlp1 = B.lin("vert_mlp1", c.d_p, fv + (c.vert_cues ? kVertexCueFeatures : 0));
  w.vert_mlp2 = B.lin("vert_mlp2", c.d_p, c.d_p);
  int width = c.d_p;
  for (size_t l = 0; l < c.sage_widths.size(); ++l) {
    const std::string p = "sage." + std::to_string(l);
    SageLayerW s;
    s.w_self = B.lin(p + ".w_self", c.sage_widths[l], width);
    s.w_neigh = B.lin(p + ".w_neigh", c.sage_widths[l], width, false);
    s.ln = B.ln(p + ".ln", c.sage_widths[l]);
    w.sage.push_back(s);
    width = c.sage_widths[l];
  }
  w.fuse = B.lin("fuse", c.d, width + c.d_p);
  w.point_fourier_B = B.vec("point_fourier.B", {c.fourier_p, 6});
  w.point_in = B.lin("point_in", c.d, fp);
  w.latents = B.vec("latents", {c.n_latents, c.d});
  w.pt_cross = B.cross_block("pt_cross", c);
  for (int l = 0; l < c.n_pt_self_layers; ++l) w.pt_self.push_back(B.self_block("pt_self." + std::to_string(l), c));
  w.pt_ln_out = B.ln("pt_ln_out", c.d);
  for (int l = 0; l < c.n_vx_layers; ++l) w.vx.push_back(B.cross_block("vx." + std::to_string(l), c));
  w.vert_ln_out = B.ln("vert_ln_out", c.d);
  w.special = B.vec("special", {2, c.d});
  w.start = B.vec("start", {c.d});
  w.chain_pos = B.vec("chain_pos", {c.chain_pos_max, c.d});
  for (int l = 0; l < c.n_dec_layers; ++l) {
    const std::string p = "dec." + std::to_string(l);
    DecoderLayerW L;
    L.ln_self = B.ln(p + ".ln_self", c.d);
    L.qkv = B.lin(p + ".self_attn.qkv", 3 * c.d, c.d);
    L.self_out = B.lin(p + ".self_attn.out", c.d, c.d);
    L.ln_cross_q = B.ln(p + ".ln_cross_q", c.d);
    L.ln_cross_z = B.ln(p + ".ln_cross_z", c.d);
    L.cross_q = B.lin(p + ".cross_attn.q", c.d, c.d);
    L.cross_kv = B.lin(p + ".cross_attn.kv", 2 * c.d, c.d);
    L.cross_out = B.lin(p + ".cross_attn.out", c.d, c.d);
    L.ln_ffn = B.ln(p + ".ln_ffn", c.d);
    L.fc1 = B.lin(p + ".ffn.fc1", c.ffn_mult * c.d, c.d);
    L.fc2 = B.lin(p + ".ffn.fc2", c.d, c.ffn_mult * c.d);
    w.dec.push_back(L);
  }
  w.dec_ln_out = B.ln("dec_ln_out", c.d);
  w.pointer = B.lin("pointer", c.d, c.d, false);
  if (c.cues) {
    w.cue_mlp1 = B.lin("cue_mlp1", c.cue_hidden, c.cue_features);
    w.cue_mlp2 = B.lin("cue_mlp2", c.cue_dim, c.cue_hidden);
    w.cue_q = B.lin("cue_q", c.cue_dim, c.d);
  }
  B.check_all_used();
  n_params_ = B.params();
  bf16_matrices_ = B.bf16_count();
}

std::shared_ptr<const Model> Model::load(const std::string& path, const ModelOptions& options) {
  wf::OpenOptions oo;
  oo.verify_checksum = options.verify_checksum;
  auto f = wf::WeightsFile::open(path, oo);
  if (!f.ok()) {
    const auto code = f.status().code() == wf::ErrorCode::io ? ErrorCode::kIo : ErrorCode::kFormat;
    // The reader's messages mostly name the file already ("PATH: not a
    // seamgen weights file"); name it once.
    const std::string& msg = f.status().message();
    throw Error(code, msg.rfind(path + ": ", 0) == 0 || msg.find(path) != std::string::npos ? msg : path + ": " + msg);
  }
  std::shared_ptr<Model> m(new Model());
  m->label_ = path;
  m->storage_->file.emplace(std::move(*f));
  m->bind(options);
  return m;
}

std::shared_ptr<const Model> Model::from_bytes(const void* bytes, size_t size, const ModelOptions& options,
                                               const std::string& label) {
  wf::OpenOptions oo;
  oo.verify_checksum = options.verify_checksum;
  oo.borrow = options.borrow_bytes;
  auto f = wf::WeightsFile::from_bytes(bytes, size, oo);
  if (!f.ok()) throw Error(ErrorCode::kFormat, label + ": " + f.status().message());
  std::shared_ptr<Model> m(new Model());
  m->label_ = label;
  m->storage_->file.emplace(std::move(*f));
  m->bind(options);
  return m;
}

std::string default_model_label() { return std::string("embedded: ") + default_model_source(); }

std::shared_ptr<const Model> Model::default_model(EncoderMath math) {
  static std::once_flag once[2];
  static std::shared_ptr<const Model> model[2];
  const int i = math == EncoderMath::kBF16 ? 1 : 0;
  std::call_once(once[i], [i, math] {
    auto bytes = default_model_bytes();
    ModelOptions mo;
    mo.encoder_math = math;
    // The build verified this file's checksum (seamgen_weights_verify);
    // everything else is still checked as for any file.
    mo.verify_checksum = false;
    mo.borrow_bytes = true;  // in the program's read-only data: used in place
    mo.prepacked = default_model_packed_bytes();
    mo.prefolded = default_model_folded_bytes();
    model[i] = from_bytes(bytes.data(), bytes.size(), mo, default_model_label());
  });
  return model[i];
}

std::span<const uint8_t> default_model_read_bytes() {
  const auto packed = default_model_packed_bytes();
  const uint32_t mask = kernels::bf16_gemm_reads_pairs() ? wf::kReadsWithDot : wf::kReadsWithoutDot;
  const auto [lo, hi] =
      wf::prepacked_read_range(packed.data(), packed.size(), Model::default_model()->file_checksum(), mask);
  if (hi <= lo) return {};
  // The weights file itself is read too (its vectors and the matrices used
  // in place); where it lies just before the packed layouts (the build puts
  // it there), the run starts with it.
  const auto file = default_model_bytes();
  const uint8_t* file_end = file.data() + file.size();
  if (packed.data() >= file_end && packed.data() - file_end < 64)
    return {file.data(), static_cast<size_t>(packed.data() + hi - file.data())};
  return packed.subspan(lo, hi - lo);
}

std::string Model::summary() const {
  std::ostringstream o;
  o << "seamgen-meshtailor-v1 d=" << cfg_.d << " heads=" << cfg_.n_heads << " dec_layers=" << cfg_.n_dec_layers
    << " sage=" << cfg_.sage_widths.size() << " latents=" << cfg_.n_latents << " points=" << cfg_.n_points
    << " params=" << n_params_ << " matrices=" << (bf16_matrices_ ? "bf16" : "f32");
  if (cfg_.cues) o << " cues=" << cfg_.cue_hidden << "x" << cfg_.cue_dim;
  if (cfg_.vert_cues) o << " vertex-cues";
  if (encoder_math_ == EncoderMath::kBF16) o << " encoder=bf16";
  return o.str();
}

}  // namespace seamgen
