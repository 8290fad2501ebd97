// Test glTF files written by hand (JSON + one binary buffer), and an
// independent reader for what seamgen writes: no tinygltf on either side, so
// a mistake shared by seamgen's reader and writer cannot hide.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gltf_test {

using json = nlohmann::json;

constexpr int kUByte = 5121, kUShort = 5123, kUInt = 5125, kFloat = 5126;

inline std::string base64_encode(const std::vector<uint8_t>& d) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  for (size_t i = 0; i < d.size(); i += 3) {
    uint32_t n = uint32_t(d[i]) << 16;
    if (i + 1 < d.size()) n |= uint32_t(d[i + 1]) << 8;
    if (i + 2 < d.size()) n |= d[i + 2];
    s += k[(n >> 18) & 63];
    s += k[(n >> 12) & 63];
    s += i + 1 < d.size() ? k[(n >> 6) & 63] : '=';
    s += i + 2 < d.size() ? k[n & 63] : '=';
  }
  return s;
}

inline std::vector<uint8_t> base64_decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
    }
  }
  return out;
}

// A glTF document under construction: JSON plus one buffer.
struct Builder {
  json j = json::object();
  std::vector<uint8_t> bin;

  Builder() {
    j["asset"] = {{"version", "2.0"}, {"generator", "seamgen tests"}};
    j["buffers"] = json::array();
    j["bufferViews"] = json::array();
    j["accessors"] = json::array();
  }
  int view(const void* data, size_t n, int target = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", n}};
    if (target) v["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + n);
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  }
  int accessor(int view, int ctype, size_t count, const std::string& type, bool normalized = false) {
    json a = {{"bufferView", view}, {"componentType", ctype}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  }
  // target: the bufferView's target (34962 = vertex attributes; 0 = none,
  // e.g. animation data, which glTF-Validator requires to have none).
  int floats(const std::vector<float>& v, const std::string& type, int ncomp, bool minmax = false,
             int target = 34962) {
    const int a = accessor(view(v.data(), v.size() * 4, target), kFloat, v.size() / ncomp, type);
    if (minmax) {
      std::vector<float> lo(ncomp, INFINITY), hi(ncomp, -INFINITY);
      for (size_t i = 0; i < v.size(); ++i) {
        lo[i % ncomp] = std::min(lo[i % ncomp], v[i]);
        hi[i % ncomp] = std::max(hi[i % ncomp], v[i]);
      }
      j["accessors"][a]["min"] = lo;
      j["accessors"][a]["max"] = hi;
    }
    return a;
  }
  int indices(const std::vector<uint32_t>& idx, int ctype) {
    std::vector<uint8_t> b;
    for (uint32_t x : idx) {
      if (ctype == kUByte) b.push_back(uint8_t(x));
      if (ctype == kUShort) {
        const uint16_t y = uint16_t(x);
        b.insert(b.end(), reinterpret_cast<const uint8_t*>(&y), reinterpret_cast<const uint8_t*>(&y) + 2);
      }
      if (ctype == kUInt) b.insert(b.end(), reinterpret_cast<const uint8_t*>(&x), reinterpret_cast<const uint8_t*>(&x) + 4);
    }
    return accessor(view(b.data(), b.size(), 34963), ctype, idx.size(), "SCALAR");
  }
  // The finished file: .gltf with the buffer as a data URI, or .glb.
  std::string gltf() const {
    json d = j;
    d["buffers"] = json::array({{{"byteLength", bin.size()},
                                 {"uri", "data:application/octet-stream;base64," + base64_encode(bin)}}});
    return d.dump(1);
  }
  std::string glb() const {
    json d = j;
    d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string js = d.dump();
    while (js.size() % 4) js += ' ';
    std::vector<uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::string out = "glTF";
    auto u32 = [&out](uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
    u32(2);
    u32(uint32_t(12 + 8 + js.size() + 8 + b.size()));
    u32(uint32_t(js.size()));
    u32(0x4E4F534A);
    out += js;
    u32(uint32_t(b.size()));
    u32(0x004E4942);
    out.append(reinterpret_cast<const char*>(b.data()), b.size());
    return out;
  }
};

// The test scene: three meshes, four nodes (one mesh instanced twice), two
// materials with an extension and extras, a morph target, an animation.
//   mesh 0 "cube": 24 vertices (per-face normals and UVs), POSITION, NORMAL,
//     TEXCOORD_0, COLOR_0 (normalized ubyte), one morph target; indexed with
//     `index_type`; material 0.
//   mesh 1 "octa": an octahedron as 8 non-indexed triangles; material 1.
//   mesh 2 "strip": a quad as a 4-vertex TRIANGLE_STRIP, and a second
//     primitive: a box of 8 shared vertices (POSITION, COLOR_0), indexed.
//   nodes: 0 cube (translation + non-uniform scale, child 1), 1 octa
//     (rotated 90° about z), 2 strip, 3 cube again.
inline Builder test_scene(int index_type = kUShort) {
  Builder b;
  std::vector<float> pos, nrm, uv, morph;
  std::vector<uint8_t> color;
  std::vector<uint32_t> idx;
  for (int axis = 0; axis < 3; ++axis)
    for (int s : {1, -1}) {
      float n[3] = {0, 0, 0}, u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
      n[axis] = float(s);
      u[(axis + 1) % 3] = 1;
      v[(axis + 2) % 3] = float(s);
      const uint32_t base = uint32_t(pos.size() / 3);
      const float cu[4] = {-1, 1, 1, -1}, cv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        for (int c = 0; c < 3; ++c) {
          pos.push_back(n[c] + cu[k] * u[c] + cv[k] * v[c]);
          nrm.push_back(n[c]);
          morph.push_back(0.1f * n[c]);
        }
        uv.push_back(cu[k] > 0 ? 1.f : 0.f);
        uv.push_back(cv[k] > 0 ? 0.f : 1.f);
        for (int c = 0; c < 4; ++c) color.push_back(uint8_t(40 * axis + 10 * k + c + (s > 0 ? 0 : 100)));
      }
      for (uint32_t t : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + t);
    }
  json cube_prim = {{"attributes",
                     {{"POSITION", b.floats(pos, "VEC3", 3, true)},
                      {"NORMAL", b.floats(nrm, "VEC3", 3)},
                      {"TEXCOORD_0", b.floats(uv, "VEC2", 2)},
                      {"COLOR_0", b.accessor(b.view(color.data(), color.size(), 34962), kUByte, 24, "VEC4", true)}}},
                    {"indices", b.indices(idx, index_type)},
                    {"material", 0},
                    {"targets", json::array({{{"POSITION", b.floats(morph, "VEC3", 3, true)}}})}};

  std::vector<float> opos, onrm;
  const float ov[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int sx : {0, 1})
    for (int sy : {2, 3})
      for (int sz : {4, 5}) {
        int t[3] = {sx, sy, sz};
        const float* a = ov[t[0]];
        const float* c = ov[t[1]];
        const float* d = ov[t[2]];
        // Counter-clockwise seen from outside: (a, c, d) when the signs multiply to +1.
        const float sign = a[0] * c[1] * d[2];
        if (sign < 0) std::swap(t[1], t[2]);
        for (int k = 0; k < 3; ++k)
          for (int q = 0; q < 3; ++q) {
            opos.push_back(ov[t[k]][q]);
            onrm.push_back((a[q] + c[q] + d[q]) / std::sqrt(3.f));
          }
      }
  json octa_prim = {{"attributes", {{"POSITION", b.floats(opos, "VEC3", 3, true)}, {"NORMAL", b.floats(onrm, "VEC3", 3)}}},
                    {"material", 1}};

  const std::vector<float> spos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  json strip_prim = {{"attributes", {{"POSITION", b.floats(spos, "VEC3", 3, true)}}}, {"mode", 5}};
  // A box with 8 shared vertices: closed, so its cuts must split vertices.
  std::vector<float> bpos;
  std::vector<uint8_t> bcol;
  for (int v = 0; v < 8; ++v) {
    for (int c = 0; c < 3; ++c) bpos.push_back(3.f + ((v >> c) & 1));
    for (int c = 0; c < 4; ++c) bcol.push_back(uint8_t(30 * v + c));
  }
  const std::vector<uint32_t> bidx = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                                      2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  json box_prim = {{"attributes", {{"POSITION", b.floats(bpos, "VEC3", 3, true)},
                                   {"COLOR_0", b.accessor(b.view(bcol.data(), bcol.size(), 34962), kUByte, 8, "VEC4", true)}}},
                   {"indices", b.indices(bidx, index_type)}};

  b.j["meshes"] = json::array({{{"name", "cube"}, {"primitives", json::array({cube_prim})}, {"weights", {0.0}}},
                               {{"name", "octa"}, {"primitives", json::array({octa_prim})}},
                               {{"name", "strip"}, {"primitives", json::array({strip_prim, box_prim})}}});
  const double h = std::sqrt(0.5);
  b.j["nodes"] = json::array({{{"name", "cube"}, {"mesh", 0}, {"translation", {1.0, 2.0, 3.0}},
                               {"scale", {2.0, 1.0, 0.5}}, {"children", {1}}, {"extras", {{"id", 7}}}},
                              {{"name", "octa"}, {"mesh", 1}, {"rotation", {0.0, 0.0, h, h}}},
                              {{"name", "strip"}, {"mesh", 2}},
                              {{"name", "cube copy"}, {"mesh", 0}, {"translation", {-5.0, 0.0, 0.0}}}});
  b.j["scenes"] = json::array({{{"nodes", {0, 2, 3}}}});
  b.j["scene"] = 0;
  b.j["materials"] = json::array(
      {{{"name", "red"},
        {"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 0.0, 0.0, 1.0}}}},
        {"emissiveFactor", {0.5, 0.0, 0.0}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2.0}}}}},
        {"extras", {{"note", "keep me"}}}},
       {{"name", "blue"}, {"doubleSided", true}}});
  b.j["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  const std::vector<float> times = {0, 1}, moves = {0, 0, 0, 0, 1, 0};
  b.j["animations"] = json::array(
      {{{"name", "bob"},
        {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}})},
        {"samplers", json::array({{{"input", b.floats(times, "SCALAR", 1, true, 0)},
                                   {"output", b.floats(moves, "VEC3", 3, false, 0)},
                                   {"interpolation", "LINEAR"}}})}}});
  b.j["extras"] = {{"pipeline", "test"}};
  return b;
}

// ---- The independent reader ----

struct File {
  json j;
  std::vector<std::vector<uint8_t>> buffers;
};

inline std::string slurp_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline File load(const std::string& path) {
  const std::string s = slurp_file(path);
  File f;
  std::vector<uint8_t> bin;
  if (s.size() >= 12 && s.compare(0, 4, "glTF") == 0) {
    auto u32 = [&s](size_t at) {
      uint32_t x;
      std::memcpy(&x, s.data() + at, 4);
      return x;
    };
    if (u32(8) != s.size()) throw std::runtime_error("glb length field is wrong");
    const uint32_t jl = u32(12);
    if (u32(16) != 0x4E4F534A) throw std::runtime_error("first chunk is not JSON");
    f.j = json::parse(s.substr(20, jl));
    const size_t b0 = 20 + jl;
    if (b0 < s.size()) {
      if (u32(b0 + 4) != 0x004E4942) throw std::runtime_error("second chunk is not BIN");
      bin.assign(s.begin() + b0 + 8, s.begin() + b0 + 8 + u32(b0));
    }
  } else {
    f.j = json::parse(s);
  }
  for (const auto& b : f.j.value("buffers", json::array())) {
    if (b.contains("uri")) {
      const std::string uri = b["uri"];
      if (uri.rfind("data:", 0) != 0) throw std::runtime_error("external buffer in output");
      f.buffers.push_back(base64_decode(uri.substr(uri.find(',') + 1)));
    } else {
      f.buffers.push_back(bin);
    }
    if (f.buffers.back().size() < b["byteLength"].get<size_t>()) throw std::runtime_error("buffer too short");
  }
  return f;
}

inline size_t comp_size(int ct) { return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : 4; }
inline size_t ncomp(const std::string& t) {
  return t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : t == "MAT4" ? 16 : 0;
}

// Raw bytes of element i of accessor a (no sparse accessors in these tests).
inline std::vector<uint8_t> element(const File& f, int a, size_t i) {
  const json& acc = f.j["accessors"][a];
  const size_t es = comp_size(acc["componentType"]) * ncomp(acc["type"]);
  if (i >= acc["count"].get<size_t>()) throw std::runtime_error("element out of range");
  const json& v = f.j["bufferViews"][acc["bufferView"].get<int>()];
  const size_t stride = v.value("byteStride", es);
  const size_t off = v.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0)) + i * stride;
  if (acc.value("byteOffset", size_t(0)) + i * stride + es > v["byteLength"].get<size_t>())
    throw std::runtime_error("accessor runs past its view");
  const auto& buf = f.buffers.at(v["buffer"].get<int>());
  if (off + es > buf.size()) throw std::runtime_error("view runs past its buffer");
  return {buf.begin() + off, buf.begin() + off + es};
}

inline double number(const File& f, int a, size_t i, int c) {
  const json& acc = f.j["accessors"][a];
  const int ct = acc["componentType"];
  const std::vector<uint8_t> e = element(f, a, i);
  const uint8_t* p = e.data() + c * comp_size(ct);
  if (ct == kFloat) {
    float x;
    std::memcpy(&x, p, 4);
    return x;
  }
  if (ct == kUByte) return p[0];
  if (ct == kUShort) {
    uint16_t x;
    std::memcpy(&x, p, 2);
    return x;
  }
  uint32_t x;
  std::memcpy(&x, p, 4);
  return x;
}

inline size_t count(const File& f, int a) { return f.j["accessors"][a]["count"].get<size_t>(); }

// Vertex index per corner of a TRIANGLES primitive (identity without indices).
inline std::vector<uint32_t> corners(const File& f, const json& prim) {
  std::vector<uint32_t> c;
  if (prim.contains("indices")) {
    const int a = prim["indices"];
    for (size_t i = 0; i < count(f, a); ++i) c.push_back(uint32_t(number(f, a, i, 0)));
  } else {
    for (size_t i = 0; i < count(f, prim["attributes"]["POSITION"]); ++i) c.push_back(uint32_t(i));
  }
  return c;
}

}  // namespace gltf_test
