// Human-readable dump of a weights file, for `seamgen info WEIGHTS`.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <ostream>

#include "seamgen/weights.h"

namespace seamgen::weights {
namespace {

constexpr size_t kMaxArrayItems = 8;

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

template <class T, class F>
std::string list(const std::vector<T>& items, F&& fmt) {
  std::string out = "[";
  const size_t shown = std::min(items.size(), kMaxArrayItems);
  for (size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + fmt(items[i]);
  if (shown < items.size()) out += ", ... (" + std::to_string(items.size()) + " total)";
  return out + "]";
}

std::string value_text(const MetaValue& v) {
  switch (v.type()) {
    case MetaType::string: return quote(std::get<std::string>(v.value));
    case MetaType::i64: return std::to_string(std::get<int64_t>(v.value));
    case MetaType::f64: return number(std::get<double>(v.value));
    case MetaType::boolean: return std::get<bool>(v.value) ? "true" : "false";
    case MetaType::i64_array:
      return list(std::get<std::vector<int64_t>>(v.value), [](int64_t x) { return std::to_string(x); });
    case MetaType::f64_array:
      return list(std::get<std::vector<double>>(v.value), [](double x) { return number(x); });
    case MetaType::string_array:
      return list(std::get<std::vector<std::string>>(v.value), [](const std::string& x) { return quote(x); });
  }
  return "?";
}

std::string pad(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}
std::string pad_left(const std::string& s, size_t width) {
  return s.size() < width ? std::string(width - s.size(), ' ') + s : s;
}

}  // namespace

void describe(const WeightsFile& file, std::ostream& out) {
  char crc[16];
  std::snprintf(crc, sizeof crc, "0x%08x", file.checksum());
  out << "seamgen weights, format version " << file.version();
  if (!file.path().empty()) out << ": " << file.path();
  out << "\n  " << file.file_size() << " bytes, alignment " << file.alignment() << ", data at offset "
      << file.data_offset() << ", crc32 " << crc
      << (file.checksum_verified() ? " (verified)" : " (not verified)") << "\n";

  const auto& entries = file.metadata().entries();
  out << "\nmetadata (" << entries.size() << (entries.size() == 1 ? " entry" : " entries") << ")\n";
  size_t key_w = 3, type_w = 4;
  for (const MetaEntry& e : entries) {
    key_w = std::max(key_w, e.key.size());
    type_w = std::max(type_w, std::string(to_string(e.value.type())).size());
  }
  for (const MetaEntry& e : entries)
    out << "  " << pad(e.key, key_w) << "  " << pad(to_string(e.value.type()), type_w) << "  "
        << value_text(e.value) << "\n";

  const auto& tensors = file.tensors();
  uint64_t total = 0;
  size_t name_w = 4, shape_w = 5, off_w = 6, bytes_w = 5;
  for (const TensorView& t : tensors) {
    total += t.nbytes;
    name_w = std::max(name_w, t.name.size());
    shape_w = std::max(shape_w, t.shape_string().size());
    off_w = std::max(off_w, std::to_string(t.offset).size());
    bytes_w = std::max(bytes_w, std::to_string(t.nbytes).size());
  }
  out << "\ntensors (" << tensors.size() << ", " << total << " bytes of data)\n";
  out << "  " << pad("name", name_w) << "  dtype  " << pad("shape", shape_w) << "  "
      << pad_left("offset", off_w) << "  " << pad_left("bytes", bytes_w) << "\n";
  for (const TensorView& t : tensors)
    out << "  " << pad(std::string(t.name), name_w) << "  " << pad(to_string(t.dtype), 5) << "  "
        << pad(t.shape_string(), shape_w) << "  " << pad_left(std::to_string(t.offset), off_w) << "  "
        << pad_left(std::to_string(t.nbytes), bytes_w) << "\n";
}

}  // namespace seamgen::weights
