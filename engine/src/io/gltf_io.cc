// glTF 2.0 in and out through tinygltf (gltf_io.h).
//
// tinygltf's implementation is compiled here (Debian's libtinygltf-dev
// header; its JSON parser is Debian's nlohmann-json), without its stb image
// codecs: images are never decoded, their bytes are carried through as they
// are (the loader and writer callbacks below), so no image can crash or slow
// the reader and none is re-encoded on output.
#include "io/gltf_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "atlas/input_uvs.h"
#include "base/error.h"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-variable"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <tiny_gltf.h>
#pragma GCC diagnostic pop

namespace seamgen {

namespace fs = std::filesystem;
namespace tg = tinygltf;

namespace {

bool ends_with_ci(const std::string& p, const std::string& ext) {
  if (p.size() < ext.size()) return false;
  for (size_t i = 0; i < ext.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(p[p.size() - ext.size() + i])) != ext[i]) return false;
  return true;
}

// tinygltf's messages are several lines; seamgen's errors are one.
std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.compare(out.size() - 2, 2, "; ") != 0) out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out.size() > 300 ? out.substr(0, 300) + "..." : out;
}

// Image callbacks: keep the encoded bytes, never decode or re-encode.
bool keep_image_bytes(tg::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void*) {
  image->image.assign(bytes, bytes + std::max(size, 0));
  image->as_is = true;
  return true;
}

std::string base64(const std::vector<unsigned char>& d) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  s.reserve((d.size() + 2) / 3 * 4);
  for (size_t i = 0; i < d.size(); i += 3) {
    const uint32_t n = (uint32_t(d[i]) << 16) | (i + 1 < d.size() ? uint32_t(d[i + 1]) << 8 : 0) |
                       (i + 2 < d.size() ? uint32_t(d[i + 2]) : 0);
    s += k[(n >> 18) & 63];
    s += k[(n >> 12) & 63];
    s += i + 1 < d.size() ? k[(n >> 6) & 63] : '=';
    s += i + 2 < d.size() ? k[n & 63] : '=';
  }
  return s;
}

// Whether an image URI names a file relative to the asset (no scheme such
// as data: or http:, not an absolute path).
bool relative_uri(const std::string& uri) {
  if (uri.empty() || uri[0] == '/' || uri[0] == '\\') return false;
  const size_t colon = uri.find(':'), slash = uri.find('/');
  return colon == std::string::npos || (slash != std::string::npos && slash < colon);
}

bool write_image_as_is(const std::string*, const std::string*, const tg::Image* image, bool, std::string* out_uri,
                       void* user) {
  if (!image->uri.empty()) {  // an external file (or a URI tinygltf did not decode): as it was
    const std::string& prefix = *static_cast<const std::string*>(user);
    *out_uri = relative_uri(image->uri) ? prefix + image->uri : image->uri;
    return true;
  }
  if (image->bufferView >= 0) return false;  // stays in its buffer view
  // It was a data URI: the same bytes again.
  *out_uri = "data:" + (image->mimeType.empty() ? std::string("application/octet-stream") : image->mimeType) +
             ";base64," + base64(image->image);
  return true;
}

// External files (buffer URIs) are confined to the asset's own folder: a URI
// is resolved against that folder only (tinygltf also tries the working
// directory, which these callbacks refuse), after percent-decoding (done by
// tinygltf) and normalising, with symbolic links followed; anything that
// lands outside the folder, and anything that is not a regular file (a FIFO,
// a device) or is larger than kMaxExternalBytes, is refused before it is
// opened. Refusals are recorded so that the error names the URI and the rule,
// and says nothing about the refused file (whether it exists, its size).
constexpr uintmax_t kMaxExternalBytes = uintmax_t(1) << 30;

struct Confinement {
  fs::path root;                   // the asset's folder, canonical
  std::string prefix;              // the folder as tinygltf joins it ("dir/"): the only search path accepted
  std::vector<std::string> refused;  // paths refused, as tinygltf asked for them
};

// The canonical form of p (symbolic links of its existing prefix resolved),
// or empty when it cannot be formed.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(fs::path(p), ec);
  if (ec) return {};
  fs::path c = fs::weakly_canonical(abs, ec);
  if (ec) return {};
  return c;
}

bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (r->empty() && std::next(r) == root.end()) break;  // trailing separator
    if (q == p.end() || *r != *q) return false;
  }
  return q != p.end();  // strictly below the folder
}

// The regular file at `path` inside the confinement, or empty (and recorded).
fs::path confined_file(const std::string& path, Confinement* c) {
  const fs::path p = resolved(path);
  std::error_code ec;
  if (p.empty() || !inside(c->root, p) || !fs::is_regular_file(p, ec)) {
    c->refused.push_back(path);
    return {};
  }
  return p;
}

std::string no_expansion(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool confined_exists(const std::string& path, void* user) {
  auto* c = static_cast<Confinement*>(user);
  const fs::path p = resolved(path);
  std::error_code ec;
  // Only a file inside the folder, looked up from the folder, "exists":
  // tinygltf's second search path, the working directory, finds nothing.
  if (path.rfind(c->prefix, 0) != 0 || p.empty() || !inside(c->root, p)) return false;
  return fs::is_regular_file(p, ec);
}

bool confined_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* c = static_cast<Confinement*>(user);
  const fs::path p = confined_file(path, c);
  if (p.empty()) {
    if (err) *err = "not a regular file inside the asset's folder";
    return false;
  }
  std::error_code ec;
  const uintmax_t size = fs::file_size(p, ec);
  if (ec || size > kMaxExternalBytes) {
    if (err) *err = ec ? "cannot be read" : "larger than 1 GiB";
    return false;
  }
  std::ifstream f(p, std::ios::binary);
  if (!f) {
    if (err) *err = "cannot be opened";
    return false;
  }
  out->resize(static_cast<size_t>(size));
  if (size > 0) f.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size));
  if (!f || static_cast<uintmax_t>(f.gcount()) != size) {
    if (err) *err = "read failed";
    return false;
  }
  return true;
}

bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "seamgen does not write files through tinygltf";
  return false;
}

// The deepest nesting of arrays and objects in JSON text (strings skipped).
// tinygltf's parser and its value copies recurse once per level, so a small
// file of deeply nested "extras" would exhaust the stack (or, nested
// objects, the memory): such files are refused before parsing. Real assets
// nest about ten levels; kMaxJsonDepth leaves room for deep extras.
constexpr int kMaxJsonDepth = 64;

int json_depth(const unsigned char* p, size_t n) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = p[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return deepest;
}

size_t component_size(int ctype) {
  const int s = tg::GetComponentSizeInBytes(static_cast<uint32_t>(ctype));
  return s > 0 ? static_cast<size_t>(s) : 0;
}
size_t num_components(int type) {
  const int s = tg::GetNumComponentsInType(static_cast<uint32_t>(type));
  return s > 0 ? static_cast<size_t>(s) : 0;
}

double read_component(const unsigned char* p, int ctype, bool normalized) {
  switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const int8_t x = static_cast<int8_t>(p[0]);
      return normalized ? std::max(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t x;
      std::memcpy(&x, p, 2);
      return normalized ? std::max(x / 32767.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t x;
      std::memcpy(&x, p, 2);
      return normalized ? x / 65535.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t x;
      std::memcpy(&x, p, 4);
      return normalized ? x / 4294967295.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t x;
      std::memcpy(&x, p, 4);
      return x;
    }
    default:
      return 0;
  }
}

// An accessor as tightly packed elements (byte stride and sparse
// substitution applied, zeros where it has no buffer view), every offset
// checked against its buffer first.
struct Dense {
  std::vector<unsigned char> bytes;
  size_t elem = 0, count = 0;
  int ctype = 0, type = 0;
  bool normalized = false;
  const unsigned char* at(size_t i) const { return bytes.data() + i * elem; }
};

class Reader {
 public:
  Reader(const tg::Model& m, const std::string& path) : m_(m), path_(path) {}
  mutable size_t zero_bytes_ = 0;  // filled by accessors without a buffer view so far

  [[noreturn]] void fail(const std::string& what, const std::string& msg) const {
    throw Error(ErrorCode::kFormat, path_ + ": " + what + ": " + msg);
  }

  // The bytes [offset, offset + length) of buffer view `v`, checked.
  const unsigned char* view_bytes(int v, size_t offset, size_t length, const std::string& what) const {
    if (v < 0 || static_cast<size_t>(v) >= m_.bufferViews.size())
      fail(what, "buffer view " + std::to_string(v) + " does not exist");
    const tg::BufferView& bv = m_.bufferViews[v];
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_.buffers.size())
      fail(what, "buffer view " + std::to_string(v) + " names buffer " + std::to_string(bv.buffer) +
                     ", which does not exist");
    const size_t size = m_.buffers[bv.buffer].data.size();
    if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset)
      fail(what, "buffer view " + std::to_string(v) + " runs past the end of buffer " + std::to_string(bv.buffer) +
                     " (" + std::to_string(bv.byteOffset) + " + " + std::to_string(bv.byteLength) + " > " +
                     std::to_string(size) + " bytes)");
    if (offset > bv.byteLength || length > bv.byteLength - offset)
      fail(what, "reads past the end of buffer view " + std::to_string(v));
    return m_.buffers[bv.buffer].data.data() + bv.byteOffset + offset;
  }

  Dense dense(int a, const std::string& what) const {
    if (a < 0 || static_cast<size_t>(a) >= m_.accessors.size())
      fail(what, "accessor " + std::to_string(a) + " does not exist");
    const tg::Accessor& acc = m_.accessors[a];
    const std::string w = what + " (accessor " + std::to_string(a) + ")";
    Dense d;
    d.ctype = acc.componentType;
    d.type = acc.type;
    d.normalized = acc.normalized;
    const size_t cs = component_size(acc.componentType), nc = num_components(acc.type);
    if (!cs || !nc) fail(w, "unknown component type or element type");
    d.elem = cs * nc;
    d.count = acc.count;
    // Bounds first, allocation after: a count can only be as large as its
    // data. An accessor without a buffer view (zeros, plus sparse values)
    // has no data to bound it: such accessors may fill at most
    // kMaxZeroBytes in all, over the whole asset (a tiny file could
    // otherwise name one huge zero accessor from many primitives).
    constexpr size_t kMaxBytes = size_t(1) << 32, kMaxZeroBytes = size_t(1) << 26;
    if (d.count > kMaxBytes / d.elem) fail(w, "count " + std::to_string(d.count) + " is too large");
    if (acc.bufferView < 0) {
      zero_bytes_ += d.count * d.elem;
      if (zero_bytes_ > kMaxZeroBytes)
        fail(w, "accessors without a buffer view fill more than 64 MiB in all (count " +
                    std::to_string(d.count) + ")");
    }
    const unsigned char* src = nullptr;
    size_t stride = d.elem;
    if (acc.bufferView >= 0 && d.count > 0) {
      if (static_cast<size_t>(acc.bufferView) < m_.bufferViews.size() && m_.bufferViews[acc.bufferView].byteStride)
        stride = m_.bufferViews[acc.bufferView].byteStride;
      if (stride < d.elem) fail(w, "byte stride " + std::to_string(stride) + " is smaller than an element");
      if (d.count - 1 > (kMaxBytes - d.elem) / stride) fail(w, "count " + std::to_string(d.count) + " is too large");
      const size_t span = (d.count - 1) * stride + d.elem;
      src = view_bytes(acc.bufferView, acc.byteOffset, span, w);
    }
    d.bytes.assign(d.count * d.elem, 0);
    if (src)
      for (size_t i = 0; i < d.count; ++i) std::memcpy(d.bytes.data() + i * d.elem, src + i * stride, d.elem);
    if (acc.sparse.isSparse) {
      const size_t n = static_cast<size_t>(std::max(acc.sparse.count, 0));
      const int ict = acc.sparse.indices.componentType;
      const size_t ics = component_size(ict);
      if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(w, "sparse indices must be unsigned integers");
      if (n > d.count) fail(w, "more sparse values than elements");
      const unsigned char* idx = view_bytes(acc.sparse.indices.bufferView,
                                            static_cast<size_t>(std::max(acc.sparse.indices.byteOffset, 0)),
                                            n * ics, w + " sparse indices");
      const unsigned char* val = view_bytes(acc.sparse.values.bufferView,
                                            static_cast<size_t>(std::max(acc.sparse.values.byteOffset, 0)),
                                            n * d.elem, w + " sparse values");
      for (size_t i = 0; i < n; ++i) {
        const size_t k = static_cast<size_t>(read_component(idx + i * ics, ict, false));
        if (k >= d.count) fail(w, "sparse index " + std::to_string(k) + " is out of range");
        std::memcpy(d.bytes.data() + k * d.elem, val + i * d.elem, d.elem);
      }
    }
    return d;
  }

  // Index list of a primitive (identity when it has no indices).
  std::vector<uint32_t> indices(const tg::Primitive& p, size_t num_vertices, const std::string& what) const {
    std::vector<uint32_t> out;
    if (p.indices < 0) {
      out.resize(num_vertices);
      for (size_t i = 0; i < num_vertices; ++i) out[i] = static_cast<uint32_t>(i);
      return out;
    }
    const Dense d = dense(p.indices, what + " indices");
    if (d.type != TINYGLTF_TYPE_SCALAR ||
        (d.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && d.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         d.ctype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      fail(what, "indices must be unsigned byte, short or int scalars");
    out.resize(d.count);
    for (size_t i = 0; i < d.count; ++i) {
      const double x = read_component(d.at(i), d.ctype, false);
      if (x >= static_cast<double>(num_vertices))
        throw Error(ErrorCode::kInvalidMesh, path_ + ": " + what + ": index " + std::to_string(static_cast<uint64_t>(x)) +
                                                 " at position " + std::to_string(i) + " is out of range (" +
                                                 std::to_string(num_vertices) + " vertices)");
      out[i] = static_cast<uint32_t>(x);
    }
    return out;
  }

 private:
  const tg::Model& m_;
  std::string path_;
};

bool is_triangle_mode(int mode) {
  return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
         mode == TINYGLTF_MODE_TRIANGLE_FAN || mode == -1;
}

// Triangles (3 indices each) of a primitive's index list, in glTF's order
// for strips and fans (specification §3.7.2.1).
std::vector<uint32_t> triangle_list(int mode, const std::vector<uint32_t>& idx) {
  std::vector<uint32_t> t;
  const size_t n = idx.size();
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < n; ++i) {
      t.push_back(idx[i]);
      t.push_back(idx[i + 1 + i % 2]);
      t.push_back(idx[i + 2 - i % 2]);
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 0; i + 2 < n; ++i) {
      t.push_back(idx[i + 1]);
      t.push_back(idx[i + 2]);
      t.push_back(idx[0]);
    }
  } else {
    t.assign(idx.begin(), idx.begin() + (n / 3) * 3);
  }
  return t;
}

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores it

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  return r;
}

Mat4 local_matrix(const tg::Node& n) {
  if (n.matrix.size() == 16) {
    Mat4 m;
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  Mat4 t = identity(), r = identity(), s = identity();
  if (n.translation.size() == 3) {
    t[12] = n.translation[0];
    t[13] = n.translation[1];
    t[14] = n.translation[2];
  }
  if (n.rotation.size() == 4) {
    const double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    r = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),     0,
         2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),     0,
         2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y), 0,
         0,                       0,                       0,                       1};
  }
  if (n.scale.size() == 3) {
    s[0] = n.scale[0];
    s[5] = n.scale[1];
    s[10] = n.scale[2];
  }
  return mul(t, mul(r, s));
}

// World matrices of all nodes; the node graph must be a forest.
std::vector<Mat4> world_matrices(const tg::Model& m, const std::string& path) {
  const size_t n = m.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (int c : m.nodes[i].children) {
      if (c < 0 || static_cast<size_t>(c) >= n)
        throw Error(ErrorCode::kFormat, path + ": node " + std::to_string(i) + " has child " + std::to_string(c) +
                                            ", which does not exist");
      if (parent[c] >= 0 || static_cast<size_t>(c) == i)
        throw Error(ErrorCode::kFormat, path + ": node " + std::to_string(c) + " has more than one parent");
      parent[c] = static_cast<int>(i);
    }
  std::vector<Mat4> world(n);
  std::vector<uint8_t> done(n, 0);
  std::vector<int> stack;
  for (size_t r = 0; r < n; ++r) {
    if (parent[r] >= 0) continue;
    world[r] = local_matrix(m.nodes[r]);
    done[r] = 1;
    stack.assign(1, static_cast<int>(r));
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int c : m.nodes[v].children) {
        world[c] = mul(world[v], local_matrix(m.nodes[c]));
        done[c] = 1;
        stack.push_back(c);
      }
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (!done[i]) throw Error(ErrorCode::kFormat, path + ": node " + std::to_string(i) + " is part of a cycle");
  return world;
}

std::string mesh_label(const tg::Model& m, size_t mi) {
  return "mesh " + std::to_string(mi) + (m.meshes[mi].name.empty() ? "" : " \"" + m.meshes[mi].name + "\"");
}

// TEXCOORD_0.. sets present without a gap.
int texcoord_sets(const tg::Primitive& p) {
  int k = 0;
  while (p.attributes.count("TEXCOORD_" + std::to_string(k))) ++k;
  return k;
}

}  // namespace

bool is_gltf_path(const std::string& path) { return ends_with_ci(path, ".gltf") || ends_with_ci(path, ".glb"); }
bool is_glb_path(const std::string& path) { return ends_with_ci(path, ".glb"); }

struct GltfAsset::Impl {
  std::string path;
  tg::Model model;
  std::vector<GltfMesh> meshes;
  std::vector<std::vector<Vec2>> uvs;  // per GltfMesh: new corner UVs (empty = none)
};

GltfAsset::GltfAsset(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfAsset::GltfAsset(GltfAsset&&) noexcept = default;
GltfAsset& GltfAsset::operator=(GltfAsset&&) noexcept = default;
GltfAsset::~GltfAsset() = default;

const std::string& GltfAsset::path() const { return impl_->path; }
const std::vector<GltfMesh>& GltfAsset::meshes() const { return impl_->meshes; }
size_t GltfAsset::num_nodes() const { return impl_->model.nodes.size(); }
size_t GltfAsset::num_materials() const { return impl_->model.materials.size(); }
size_t GltfAsset::num_mesh_slots() const { return impl_->model.meshes.size(); }

GltfAsset GltfAsset::read(const std::string& path, int uv_set) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::kIo, path + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(ErrorCode::kIo, path + ": is a directory");
  std::vector<unsigned char> bytes;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(ErrorCode::kIo, path + ": cannot open for reading");
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (f.bad()) throw Error(ErrorCode::kIo, path + ": read failed");
  }
  if (bytes.empty()) throw Error(ErrorCode::kFormat, path + ": empty file");
  if (bytes.size() > std::numeric_limits<uint32_t>::max())
    throw Error(ErrorCode::kFormat, path + ": larger than 4 GiB, which glTF cannot address");
  const fs::path parent = fs::path(path).parent_path();
  const std::string base_dir = parent.empty() ? std::string(".") : parent.string();
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  {
    const unsigned char* js = bytes.data();
    size_t jn = bytes.size();
    if (binary && bytes.size() >= 20) {  // the first chunk (JSON) of a .glb
      uint32_t len = 0;
      std::memcpy(&len, bytes.data() + 12, 4);
      js = bytes.data() + 20;
      jn = std::min<size_t>(len, bytes.size() - 20);
    }
    if (json_depth(js, jn) > kMaxJsonDepth)
      throw Error(ErrorCode::kFormat, path + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                          " levels (a glTF asset needs about ten)");
  }
  tg::TinyGLTF ctx;
  ctx.SetImageLoader(keep_image_bytes, nullptr);
  Confinement confine;
  confine.root = resolved(base_dir);
  if (confine.root.empty()) throw Error(ErrorCode::kIo, path + ": cannot resolve the file's folder");
  confine.prefix = base_dir.back() == '/' ? base_dir : base_dir + "/";
  tg::FsCallbacks fs_cb{};
  fs_cb.FileExists = confined_exists;
  fs_cb.ExpandFilePath = no_expansion;
  fs_cb.ReadWholeFile = confined_read;
  fs_cb.WriteWholeFile = refuse_write;
  fs_cb.user_data = &confine;
  ctx.SetFsCallbacks(fs_cb);
  std::string err, warn;
  bool ok = false;
  try {
    ok = binary ? ctx.LoadBinaryFromMemory(&impl->model, &err, &warn, bytes.data(),
                                           static_cast<unsigned int>(bytes.size()), base_dir)
                : ctx.LoadASCIIFromString(&impl->model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                          static_cast<unsigned int>(bytes.size()), base_dir);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  if (!ok) {
    // A buffer that is not a file inside the asset's folder: say which URI and
    // why, and nothing of what lies outside (no tinygltf message, which would
    // name the resolved path and, for a size mismatch, the file's size).
    if (!confine.refused.empty() || err.find("File not found") != std::string::npos) {
      std::string uri = confine.refused.empty() ? std::string() : confine.refused.front();
      const std::string tag = "File not found : ";
      const size_t at = err.find(tag);
      if (at != std::string::npos) uri = err.substr(at + tag.size(), err.find('\n', at) - at - tag.size());
      if (uri.size() > 200) uri = uri.substr(0, 200) + "...";
      throw Error(ErrorCode::kFormat,
                  path + ": buffer URI '" + uri +
                      "' is not a regular file inside the asset's folder (external files must lie in that folder "
                      "or below it; data: URIs are always read)");
    }
    const std::string msg = one_line(err.empty() ? warn : err);
    throw Error(ErrorCode::kFormat, path + ": not a readable glTF 2.0 " + (binary ? "binary (.glb)" : "file") +
                                        (msg.empty() ? std::string() : ": " + msg));
  }
  const tg::Model& m = impl->model;
  for (const std::vector<std::string>* list : {&m.extensionsRequired, &m.extensionsUsed})
    for (const std::string& e : *list)
      if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression")
        throw Error(ErrorCode::kFormat, path + ": uses " + e + ", which seamgen does not decode (decompress it first)");

  const std::vector<Mat4> world = world_matrices(m, path);
  std::vector<int> first_node(m.meshes.size(), -1), instances(m.meshes.size(), 0);
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const int mi = m.nodes[i].mesh;
    if (mi < 0) continue;
    if (static_cast<size_t>(mi) >= m.meshes.size())
      throw Error(ErrorCode::kFormat, path + ": node " + std::to_string(i) + " uses mesh " + std::to_string(mi) +
                                          ", which does not exist");
    if (first_node[mi] < 0) first_node[mi] = static_cast<int>(i);
    ++instances[mi];
  }

  const Reader rd(m, path);
  for (size_t mi = 0; mi < m.meshes.size(); ++mi) {
    GltfMesh gm;
    gm.mesh = static_cast<int>(mi);
    gm.name = m.meshes[mi].name;
    gm.instances = instances[mi];
    gm.node = first_node[mi];
    if (gm.node >= 0 && m.nodes[gm.node].skin >= 0) gm.node = -1;  // skinned: the bind pose, in mesh space
    const Mat4 xf = gm.node >= 0 ? world[gm.node] : identity();
    gm.soup.path = path + " " + mesh_label(m, mi);
    gm.primitive_material.assign(m.meshes[mi].primitives.size(), -1);
    for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); ++pi) {
      const tg::Primitive& p = m.meshes[mi].primitives[pi];
      gm.primitive_material[pi] = p.material >= 0 && static_cast<size_t>(p.material) < m.materials.size() ? p.material : -1;
      const std::string what = mesh_label(m, mi) + " primitive " + std::to_string(pi);
      if (!is_triangle_mode(p.mode)) {
        ++gm.other_primitives;
        continue;
      }
      const auto pos_it = p.attributes.find("POSITION");
      if (pos_it == p.attributes.end()) rd.fail(what, "has no POSITION attribute");
      const Dense pos = rd.dense(pos_it->second, what + " POSITION");
      if (pos.type != TINYGLTF_TYPE_VEC3) rd.fail(what, "POSITION must be VEC3");
      const size_t nv = pos.count;
      // Every attribute and morph target must be readable and as long as POSITION.
      auto check_all = [&](const std::map<std::string, int>& attrs, const std::string& where) {
        for (const auto& [name, a] : attrs) {
          const Dense d = rd.dense(a, where + " " + name);
          if (d.count != nv)
            rd.fail(where + " " + name, "has " + std::to_string(d.count) + " elements, POSITION " + std::to_string(nv));
        }
      };
      check_all(p.attributes, what);
      for (size_t t = 0; t < p.targets.size(); ++t) check_all(p.targets[t], what + " target " + std::to_string(t));
      const std::vector<uint32_t> tris = triangle_list(p.mode, rd.indices(p, nv, what));

      Dense uv;
      const std::string uv_name = "TEXCOORD_" + std::to_string(uv_set);
      const auto uv_it = p.attributes.find(uv_name);
      const bool has_uv = uv_it != p.attributes.end();
      if (has_uv) uv = rd.dense(uv_it->second, what + " " + uv_name);
      const bool uv_ok = has_uv && uv.type == TINYGLTF_TYPE_VEC2;

      const size_t base = gm.soup.positions.size();
      const size_t cs = component_size(pos.ctype);
      for (size_t v = 0; v < nv; ++v) {
        double q[3];
        for (int k = 0; k < 3; ++k) q[k] = read_component(pos.at(v) + k * cs, pos.ctype, pos.normalized);
        Vec3 w;
        for (int r = 0; r < 3; ++r) w[r] = xf[r] * q[0] + xf[4 + r] * q[1] + xf[8 + r] * q[2] + xf[12 + r];
        gm.soup.positions.push_back(w);
        gm.vertex_primitive.push_back(static_cast<int>(pi));
        gm.vertex_index.push_back(static_cast<uint32_t>(v));
      }
      const size_t ucs = uv_ok ? component_size(uv.ctype) : 0;
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        std::vector<int64_t> f(3);
        std::vector<Vec2> fu;
        for (int k = 0; k < 3; ++k) {
          f[k] = static_cast<int64_t>(base + tris[t + k]);
          if (uv_ok) {
            const unsigned char* e = uv.at(tris[t + k]);
            fu.push_back({read_component(e, uv.ctype, uv.normalized), 1.0 - read_component(e + ucs, uv.ctype, uv.normalized)});
          }
        }
        gm.soup.add_face(f, fu);
        gm.face_primitive.push_back(static_cast<int>(pi));
      }
      ++gm.triangle_primitives;
    }
    if (gm.triangle_primitives > 0 && gm.soup.num_faces() > 0) impl->meshes.push_back(std::move(gm));
  }
  impl->uvs.resize(impl->meshes.size());
  return GltfAsset(std::move(impl));
}

void GltfAsset::set_uvs(size_t i, std::vector<Vec2> corner_uv) {
  if (i >= impl_->meshes.size()) throw Error(ErrorCode::kInvalidArgument, "set_uvs: no mesh " + std::to_string(i));
  if (corner_uv.size() != impl_->meshes[i].soup.corner_vertex.size())
    throw Error(ErrorCode::kInvalidArgument, "set_uvs: " + std::to_string(corner_uv.size()) + " UVs for " +
                                                 std::to_string(impl_->meshes[i].soup.corner_vertex.size()) +
                                                 " corners");
  impl_->uvs[i] = std::move(corner_uv);
}

std::string GltfAsset::write(const GltfWriteOptions& opt, GltfWriteReport* report) const {
  const tg::Model& in = impl_->model;
  const std::string& path = impl_->path;
  if (opt.uv_set < 0 || opt.uv_set > 31)
    throw Error(ErrorCode::kInvalidArgument, "--uv-set must be between 0 and 31");
  tg::Model out = in;
  GltfWriteReport rep;
  const Reader rd(in, path);

  // How many places name each accessor, so one used once is replaced in
  // place and one shared is copied (its last user takes it over).
  std::vector<int> refs(in.accessors.size(), 0);
  auto ref = [&](int a) {
    if (a >= 0 && static_cast<size_t>(a) < refs.size()) ++refs[a];
  };
  for (const tg::Mesh& mesh : in.meshes)
    for (const tg::Primitive& p : mesh.primitives) {
      for (const auto& [n, a] : p.attributes) ref(a);
      ref(p.indices);
      for (const auto& t : p.targets)
        for (const auto& [n, a] : t) ref(a);
    }
  for (const tg::Skin& s : in.skins) ref(s.inverseBindMatrices);
  for (const tg::Animation& an : in.animations)
    for (const tg::AnimationSampler& s : an.samplers) {
      ref(s.input);
      ref(s.output);
    }

  std::map<int, std::vector<unsigned char>> new_view_bytes;  // out buffer view → its bytes
  auto put = [&](int old, tg::Accessor meta, std::vector<unsigned char> bytes, int target) -> int {
    tg::BufferView bv;
    bv.buffer = 0;
    bv.byteLength = bytes.size();
    bv.target = target;
    const int view = static_cast<int>(out.bufferViews.size());
    out.bufferViews.push_back(bv);
    new_view_bytes[view] = std::move(bytes);
    meta.bufferView = view;
    meta.byteOffset = 0;
    meta.sparse.isSparse = false;
    meta.sparse.count = 0;
    if (old >= 0 && static_cast<size_t>(old) < refs.size()) {
      if (refs[old] == 1) {
        refs[old] = 0;
        out.accessors[old] = std::move(meta);
        return old;
      }
      --refs[old];
    }
    out.accessors.push_back(std::move(meta));
    return static_cast<int>(out.accessors.size() - 1);
  };

  for (size_t gi = 0; gi < impl_->meshes.size(); ++gi) {
    const std::vector<Vec2>& uvs = impl_->uvs[gi];
    if (uvs.empty()) continue;
    const GltfMesh& gm = impl_->meshes[gi];
    const size_t nf = gm.soup.num_faces();
    size_t f = 0;
    while (f < nf) {
      const int pi = gm.face_primitive[f];
      size_t f_end = f;
      while (f_end < nf && gm.face_primitive[f_end] == pi) ++f_end;
      const tg::Primitive& ip = in.meshes[gm.mesh].primitives[pi];
      tg::Primitive& op = out.meshes[gm.mesh].primitives[pi];
      const std::string what = mesh_label(in, gm.mesh) + " primitive " + std::to_string(pi);
      if (texcoord_sets(ip) < opt.uv_set)
        throw Error(ErrorCode::kInvalidArgument,
                    path + ": " + what + " has " + std::to_string(texcoord_sets(ip)) + " TEXCOORD sets, so the UVs " +
                        "cannot go to TEXCOORD_" + std::to_string(opt.uv_set) +
                        " (glTF sets must be consecutive; use --uv-set " + std::to_string(texcoord_sets(ip)) + ")");
      const size_t nv = in.accessors[ip.attributes.at("POSITION")].count;

      // Output vertices: a glTF vertex keeps its index for the first UV its
      // corners have; each further UV gets a copy at the end.
      const size_t ncorner = (f_end - f) * 3;
      std::vector<uint32_t> corner_out(ncorner);
      std::vector<uint32_t> src(nv);
      std::vector<std::array<float, 2>> out_uv(nv, {0.f, 0.f});
      for (size_t v = 0; v < nv; ++v) src[v] = static_cast<uint32_t>(v);
      std::vector<std::vector<std::pair<uint64_t, uint32_t>>> seen(nv);
      for (size_t c = 0; c < ncorner; ++c) {
        const size_t sc = gm.soup.face_offsets[f] + c;
        const uint32_t v = gm.vertex_index[gm.soup.corner_vertex[sc]];
        const std::array<float, 2> u{static_cast<float>(uvs[sc][0]), static_cast<float>(1.0 - uvs[sc][1])};
        uint32_t bu, bv;
        std::memcpy(&bu, &u[0], 4);
        std::memcpy(&bv, &u[1], 4);
        const uint64_t key = (uint64_t(bu) << 32) | bv;
        auto& list = seen[v];
        auto it = std::find_if(list.begin(), list.end(), [key](const auto& e) { return e.first == key; });
        uint32_t o;
        if (it != list.end()) {
          o = it->second;
        } else {
          o = list.empty() ? v : static_cast<uint32_t>(src.size());
          if (!list.empty()) {
            src.push_back(v);
            out_uv.push_back(u);
          } else {
            out_uv[v] = u;
          }
          list.push_back({key, o});
        }
        corner_out[c] = o;
      }
      const size_t n_out = src.size();
      const bool split = n_out > nv;
      // Indices change only with splits; strips and fans become lists.
      const bool restructure = split || (ip.mode != TINYGLTF_MODE_TRIANGLES && ip.mode != -1);

      // Every other attribute and morph target, copied to the new vertices.
      auto copy_attrs = [&](const std::map<std::string, int>& ia, std::map<std::string, int>& oa,
                            const std::string& where, bool skip_uv) {
        for (const auto& [name, a] : ia) {
          if (skip_uv && name == "TEXCOORD_" + std::to_string(opt.uv_set)) continue;
          if (!split) continue;  // unchanged
          const Dense d = rd.dense(a, where + " " + name);
          std::vector<unsigned char> b(n_out * d.elem);
          for (size_t i = 0; i < n_out; ++i) std::memcpy(b.data() + i * d.elem, d.at(src[i]), d.elem);
          tg::Accessor meta = in.accessors[a];
          meta.count = n_out;
          oa[name] = put(a, std::move(meta), std::move(b), TINYGLTF_TARGET_ARRAY_BUFFER);
        }
      };
      copy_attrs(ip.attributes, op.attributes, what, true);
      for (size_t t = 0; t < ip.targets.size(); ++t)
        copy_attrs(ip.targets[t], op.targets[t], what + " target " + std::to_string(t), false);

      // The new UVs.
      {
        const std::string set = "TEXCOORD_" + std::to_string(opt.uv_set);
        const auto it = ip.attributes.find(set);
        const int old = it == ip.attributes.end() ? -1 : it->second;
        tg::Accessor meta;
        if (old >= 0) {
          meta.name = in.accessors[old].name;
          meta.extras = in.accessors[old].extras;
        }
        meta.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        meta.type = TINYGLTF_TYPE_VEC2;
        meta.normalized = false;
        meta.count = n_out;
        std::vector<unsigned char> b(n_out * 8);
        std::memcpy(b.data(), out_uv.data(), b.size());
        op.attributes[set] = put(old, std::move(meta), std::move(b), TINYGLTF_TARGET_ARRAY_BUFFER);
      }

      // Indices: the original component type while it can hold the new
      // vertex count, else the next wider one.
      if (restructure) {
        int ct = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        if (ip.indices >= 0 && static_cast<size_t>(ip.indices) < in.accessors.size())
          ct = in.accessors[ip.indices].componentType;
        if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && n_out > 255) ct = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && n_out > 65535) ct = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        const size_t cs = component_size(ct);
        std::vector<unsigned char> b(ncorner * cs);
        for (size_t c = 0; c < ncorner; ++c) {
          const uint32_t x = corner_out[c];
          if (cs == 1) {
            b[c] = static_cast<unsigned char>(x);
          } else if (cs == 2) {
            const uint16_t y = static_cast<uint16_t>(x);
            std::memcpy(b.data() + 2 * c, &y, 2);
          } else {
            std::memcpy(b.data() + 4 * c, &x, 4);
          }
        }
        tg::Accessor meta;
        if (ip.indices >= 0) {
          meta.name = in.accessors[ip.indices].name;
          meta.extras = in.accessors[ip.indices].extras;
          meta.extensions = in.accessors[ip.indices].extensions;
        }
        meta.componentType = ct;
        meta.type = TINYGLTF_TYPE_SCALAR;
        meta.count = ncorner;
        op.indices = put(ip.indices, std::move(meta), std::move(b), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        op.mode = TINYGLTF_MODE_TRIANGLES;
      }
      ++rep.primitives_rewritten;
      rep.vertices_in += nv;
      rep.vertices_out += n_out;
      f = f_end;
    }
  }
  rep.split_vertices = rep.vertices_out - rep.vertices_in;

  // Buffer views no one uses any more (they held replaced accessors) are
  // dropped; the rest, and the new ones, go into one buffer.
  const size_t nviews = out.bufferViews.size();
  std::vector<uint8_t> was_used(in.bufferViews.size(), 0), used(nviews, 0);
  auto mark = [](std::vector<uint8_t>& u, int v) {
    if (v >= 0 && static_cast<size_t>(v) < u.size()) u[v] = 1;
  };
  auto mark_model = [&](const tg::Model& m, std::vector<uint8_t>& u) {
    for (const tg::Accessor& a : m.accessors) {
      mark(u, a.bufferView);
      if (a.sparse.isSparse) {
        mark(u, a.sparse.indices.bufferView);
        mark(u, a.sparse.values.bufferView);
      }
    }
    for (const tg::Image& im : m.images) mark(u, im.bufferView);
  };
  mark_model(in, was_used);
  mark_model(out, used);
  std::vector<int> remap(nviews, -1);
  std::vector<tg::BufferView> views;
  std::vector<unsigned char> data;
  for (size_t v = 0; v < nviews; ++v) {
    const bool old = v < in.bufferViews.size();
    if (old && was_used[v] && !used[v] && out.bufferViews[v].extensions.empty()) {
      ++rep.dropped_buffer_views;
      continue;
    }
    tg::BufferView bv = out.bufferViews[v];
    const unsigned char* bytes;
    size_t len;
    if (old) {
      bytes = rd.view_bytes(static_cast<int>(v), 0, bv.byteLength, "buffer view " + std::to_string(v));
      len = bv.byteLength;
    } else {
      const auto& nb = new_view_bytes.at(static_cast<int>(v));
      bytes = nb.data();
      len = nb.size();
    }
    while (data.size() % 4) data.push_back(0);
    bv.buffer = 0;
    bv.byteOffset = data.size();
    bv.byteLength = len;
    data.insert(data.end(), bytes, bytes + len);
    remap[v] = static_cast<int>(views.size());
    views.push_back(std::move(bv));
  }
  auto re = [&](int& v) {
    if (v >= 0 && static_cast<size_t>(v) < remap.size()) v = remap[v];
  };
  for (tg::Accessor& a : out.accessors) {
    re(a.bufferView);
    if (a.sparse.isSparse) {
      re(a.sparse.indices.bufferView);
      re(a.sparse.values.bufferView);
    }
  }
  for (tg::Image& im : out.images) re(im.bufferView);
  out.bufferViews = std::move(views);
  tg::Buffer buf;
  if (!in.buffers.empty()) {
    buf.name = in.buffers[0].name;
    buf.extras = in.buffers[0].extras;
    buf.extensions = in.buffers[0].extensions;
  }
  while (data.size() % 4) data.push_back(0);
  buf.data = std::move(data);
  out.buffers.clear();
  if (!buf.data.empty()) out.buffers.push_back(std::move(buf));

  tg::TinyGLTF ctx;
  std::string prefix = opt.image_uri_prefix;
  ctx.SetImageWriter(write_image_as_is, &prefix);
  std::ostringstream s;
  if (!ctx.WriteGltfSceneToStream(&out, s, true, opt.binary))
    throw Error(ErrorCode::kInternal, path + ": writing the glTF failed");
  std::string bytes = s.str();
  rep.bytes = bytes.size();
  if (report) *report = rep;
  return bytes;
}

std::vector<Vec2> corner_uvs_from_atlas(const InputMesh& in, const Mesh& m,
                                        const std::vector<std::array<Vec2, 3>>& tri_uv,
                                        const std::vector<int>& tri_chart, size_t* filled) {
  std::vector<Vec2> uv(in.corner_vertex.size(), Vec2{0, 0});
  std::vector<uint8_t> set(uv.size(), 0);
  for (size_t t = 0; t < m.num_tris() && t < tri_uv.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t c = m.tri_input_corner[t][k];
      if (c < uv.size()) {
        uv[c] = tri_uv[t][k];
        set[c] = 1;
      }
    }
  // Faces build_mesh dropped: atlas/input_uvs.h (as the API and the OBJ writer).
  const InputUvFill filler(m, tri_uv, tri_chart);
  size_t nfilled = 0;
  for (size_t f = 0; f < in.num_faces(); ++f) {
    const uint32_t c0 = in.face_offsets[f], c1 = in.face_offsets[f + 1];
    bool missing = false;
    for (uint32_t c = c0; c < c1; ++c) missing = missing || !set[c];
    if (!missing) continue;
    ++nfilled;
    filler.fill(in.corner_vertex.data() + c0, c1 - c0, -1, uv.data() + c0, set.data() + c0);
  }
  if (filled) *filled = nfilled;
  return uv;
}

}  // namespace seamgen
