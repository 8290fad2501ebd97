// Reader of the prepacked sidecar (seamgen/prepacked.h).
#include "seamgen/prepacked.h"

#include <algorithm>
#include <cstring>

namespace seamgen::weights {

std::vector<PrepackedView> parse_prepacked(const void* bytes, size_t size, uint32_t checksum) {
  const auto* p = static_cast<const uint8_t*>(bytes);
  std::vector<PrepackedView> out;
  if (!p || size < 24 || reinterpret_cast<uintptr_t>(p) % 64 != 0) return {};
  if (std::memcmp(p, kPrepackedMagic, 8) != 0) return {};
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, p + at, 4);
    return v;
  };
  auto u64 = [&](size_t at) {
    uint64_t v;
    std::memcpy(&v, p + at, 8);
    return v;
  };
  const uint32_t count = u32(8);
  if (u32(16) != checksum) return {};
  size_t at = 24;
  for (uint32_t i = 0; i < count; ++i) {
    if (at + 4 > size) return {};
    const uint32_t len = u32(at);
    at += 4;
    if (len > size || at + len > size) return {};
    PrepackedView v;
    v.name = std::string_view(reinterpret_cast<const char*>(p + at), len);
    at = (at + len + 7) / 8 * 8;
    if (at + 40 > size) return {};
    v.layout = u32(at);
    v.reads = u32(at + 4);
    v.n = u64(at + 8);
    v.k = u64(at + 16);
    const uint64_t off = u64(at + 24);
    v.nbytes = u64(at + 32);
    at += 40;
    if (v.layout > 2 || off % 64 != 0 || off > size || v.nbytes > size - off) return {};
    const uint64_t panels = (v.n + 63) / 64;
    // Rows per panel: k (f32 and bf16 panels), or ceil(k / 2) pairs of
    // two bf16 each (the pairs layout: 4 bytes per column and pair).
    const uint64_t rows = v.layout == 2 ? (v.k + 1) / 2 : v.k;
    if (rows != 0 && panels > v.nbytes / (rows * 64)) return {};
    if (v.nbytes != panels * rows * 64 * (v.layout == 1 ? 2 : 4)) return {};
    v.data = p + off;
    out.push_back(v);
  }
  return out;
}

std::pair<size_t, size_t> prepacked_read_range(const void* bytes, size_t size, uint32_t checksum, uint32_t mask) {
  const auto* p = static_cast<const uint8_t*>(bytes);
  size_t lo = size, hi = 0;
  for (const PrepackedView& v : parse_prepacked(bytes, size, checksum)) {
    if ((v.reads & mask) == 0) continue;
    const auto a = static_cast<size_t>(static_cast<const uint8_t*>(v.data) - p);
    lo = std::min(lo, a);
    hi = std::max(hi, a + static_cast<size_t>(v.nbytes));
  }
  return lo < hi ? std::pair<size_t, size_t>{lo, hi} : std::pair<size_t, size_t>{0, 0};
}

namespace {

void put32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
void put64(std::string& s, uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }

}  // namespace

std::string write_prepacked(const std::vector<PrepackedEntry>& items, uint32_t checksum) {
  std::string head(kPrepackedMagic, 8);
  put32(head, static_cast<uint32_t>(items.size()));
  put32(head, 0);
  put32(head, checksum);
  put32(head, 0);
  // Table size first, then the data offsets.
  size_t table = head.size();
  for (const PrepackedEntry& it : items) table += (4 + it.name.size() + 7) / 8 * 8 + 40;
  size_t off = (table + 63) / 64 * 64;
  std::vector<size_t> offsets;
  for (const PrepackedEntry& it : items) {
    offsets.push_back(off);
    off = (off + it.data.size() + 63) / 64 * 64;
  }
  for (size_t i = 0; i < items.size(); ++i) {
    const PrepackedEntry& it = items[i];
    put32(head, static_cast<uint32_t>(it.name.size()));
    head += it.name;
    while (head.size() % 8) head += '\0';
    put32(head, it.layout);
    put32(head, it.reads);
    put64(head, it.n);
    put64(head, it.k);
    put64(head, offsets[i]);
    put64(head, it.data.size());
  }
  std::string blob = head;
  for (size_t i = 0; i < items.size(); ++i) {
    blob.resize(offsets[i], '\0');
    blob.append(items[i].data.data(), items[i].data.size());
  }
  return blob;
}

}  // namespace seamgen::weights
