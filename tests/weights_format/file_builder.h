// Test-only byte-level builder for weights files (weights_format/SPEC.md).
// Every field can be overridden so that each test can hand-craft exactly one
// defect; reseal() recomputes the checksum after a manual edit.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "seamgen/weights.h"

namespace seamgen_test {

using Bytes = std::vector<uint8_t>;

inline void put_u8(Bytes& b, uint8_t v) { b.push_back(v); }
inline void put_u32(Bytes& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
inline void put_u64(Bytes& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
inline void put_f64(Bytes& b, double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  put_u64(b, u);
}
inline void put_str(Bytes& b, const std::string& s) {
  put_u64(b, s.size());
  b.insert(b.end(), s.begin(), s.end());
}
inline void set_u32(Bytes& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
inline void set_u64(Bytes& b, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
inline uint64_t get_u64(const Bytes& b, size_t at) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + i];
  return v;
}

// Recomputes the CRC-32 field (bytes 24..27) over the rest of the image.
inline void reseal(Bytes& b) {
  uint32_t crc = seamgen::weights::crc32(b.data(), 24);
  crc = seamgen::weights::crc32(b.data() + 28, b.size() - 28, crc);
  set_u32(b, 24, crc);
}

// Metadata value encodings (type code + value).
inline Bytes meta_string(const std::string& s) {
  Bytes b;
  put_u32(b, 0);
  put_str(b, s);
  return b;
}
inline Bytes meta_i64(int64_t v) {
  Bytes b;
  put_u32(b, 1);
  put_u64(b, static_cast<uint64_t>(v));
  return b;
}
inline Bytes meta_f64(double v) {
  Bytes b;
  put_u32(b, 2);
  put_f64(b, v);
  return b;
}
inline Bytes meta_bool(uint8_t v) {
  Bytes b;
  put_u32(b, 3);
  put_u8(b, v);
  return b;
}
inline Bytes meta_i64_array(const std::vector<int64_t>& v) {
  Bytes b;
  put_u32(b, 4);
  put_u64(b, v.size());
  for (int64_t x : v) put_u64(b, static_cast<uint64_t>(x));
  return b;
}
inline Bytes meta_f64_array(const std::vector<double>& v) {
  Bytes b;
  put_u32(b, 5);
  put_u64(b, v.size());
  for (double x : v) put_f64(b, x);
  return b;
}
inline Bytes meta_string_array(const std::vector<std::string>& v) {
  Bytes b;
  put_u32(b, 6);
  put_u64(b, v.size());
  for (const auto& x : v) put_str(b, x);
  return b;
}

struct TensorSpec {
  TensorSpec(std::string n, uint32_t dt, std::vector<uint64_t> d, Bytes bytes = {})
      : name(std::move(n)), dtype(dt), dims(std::move(d)), data(std::move(bytes)) {}
  std::string name;
  uint32_t dtype = 0;
  std::vector<uint64_t> dims;
  Bytes data;                       // stored bytes
  std::optional<uint64_t> offset;   // override the laid-out offset
  std::optional<uint64_t> nbytes;   // override data.size()
};

struct FileSpec {
  std::vector<std::pair<std::string, Bytes>> metadata = {
      {"general.architecture", meta_string("seamgen-test")}};
  std::vector<TensorSpec> tensors;
  uint32_t version = 1;
  uint32_t alignment = 64;
  std::optional<uint64_t> metadata_count, tensor_count, data_offset, file_size;

  // Lays the file out as a conforming writer would, applying the overrides.
  Bytes build() const {
    Bytes body;  // metadata + table, starting at offset 64
    for (const auto& [key, value] : metadata) {
      put_str(body, key);
      body.insert(body.end(), value.begin(), value.end());
    }
    size_t table_size = 0;
    for (const auto& t : tensors) table_size += 8 + t.name.size() + 8 + 8 * t.dims.size() + 16;
    const uint64_t data_start = (64 + body.size() + table_size + alignment - 1) / alignment * alignment;
    std::vector<uint64_t> offsets;
    uint64_t off = data_start, end = data_start;
    for (const auto& t : tensors) {
      const uint64_t o = t.offset.value_or(off);
      offsets.push_back(o);
      put_str(body, t.name);
      put_u32(body, t.dtype);
      put_u32(body, static_cast<uint32_t>(t.dims.size()));
      for (uint64_t d : t.dims) put_u64(body, d);
      put_u64(body, o);
      put_u64(body, t.nbytes.value_or(t.data.size()));
      if (!t.offset) off = (off + t.data.size() + alignment - 1) / alignment * alignment;
      if (!t.offset) end = o + t.data.size();
    }
    Bytes file(std::begin(seamgen::weights::kMagic), std::end(seamgen::weights::kMagic));
    put_u32(file, version);
    put_u32(file, alignment);
    put_u64(file, 0);  // file_size, set below
    put_u32(file, 0);  // checksum
    put_u32(file, 0);
    put_u64(file, metadata_count.value_or(metadata.size()));
    put_u64(file, tensor_count.value_or(tensors.size()));
    put_u64(file, data_offset.value_or(data_start));
    put_u64(file, 0);
    file.insert(file.end(), body.begin(), body.end());
    file.resize(std::max<uint64_t>(data_start, file.size()), 0);
    file.resize(std::max<uint64_t>(end, file.size()), 0);
    for (size_t i = 0; i < tensors.size(); ++i)
      if (!tensors[i].offset && !tensors[i].data.empty())
        std::memcpy(file.data() + offsets[i], tensors[i].data.data(), tensors[i].data.size());
    set_u64(file, 16, file_size.value_or(file.size()));
    reseal(file);
    return file;
  }
};

template <class T>
Bytes raw(const std::vector<T>& values) {
  Bytes b(values.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), values.data(), b.size());
  return b;
}

}  // namespace seamgen_test
