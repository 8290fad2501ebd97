// seamgen — the prepacked sidecar of an embedded weights file.
//
// The build packs the default model's Linear weights into the panel layouts
// the engine computes with (seamgen/kernels/kernels.h, PackedMatrix; the
// same for every SIMD target) and embeds them next to the weights file, so
// a process reads them in place instead of packing them (seamgen_prepack).
//
// Byte layout (little-endian):
//   0   "SGPACK01"
//   8   u32 count, u32 0
//   16  u32 checksum of the weights file it was made from (its header's)
//   20  u32 0
//   24  count entries of: u32 name_len, name bytes, pad to 8,
//       u32 layout (0 = f32 panels, 1 = interleaved bf16 panels,
//       2 = bf16 pairs, the operand layout of vdpbf16ps),
//       u32 reads (a hint, 0 = none: bit 0 set when a process reads the
//       entry with the default settings where the encoder's products use
//       vdpbf16ps, bit 1 where they do not),
//       u64 n, u64 k, u64 offset, u64 nbytes
//   data at 64-byte aligned offsets from the start of the blob.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace seamgen::weights {

inline constexpr char kPrepackedMagic[8] = {'S', 'G', 'P', 'A', 'C', 'K', '0', '1'};
// An entry's `reads` bits.
inline constexpr uint32_t kReadsWithDot = 1, kReadsWithoutDot = 2;

struct PrepackedView {
  std::string_view name;  // the tensor, e.g. "dec.0.self_attn.qkv.weight"
  uint32_t layout = 0;    // 0 f32 panels, 1 interleaved bf16 panels, 2 bf16 pairs
  uint32_t reads = 0;     // kReadsWithDot | kReadsWithoutDot, a hint
  uint64_t n = 0, k = 0;  // the matrix [n, k]
  const void* data = nullptr;
  uint64_t nbytes = 0;
};

// The entries of a prepacked blob made from the weights file whose header
// checksum is `checksum`; empty when the blob is malformed, made from
// another file, or not 64-byte aligned.
std::vector<PrepackedView> parse_prepacked(const void* bytes, size_t size, uint32_t checksum);

// [begin, end) offsets in the blob spanning the data of every entry whose
// `reads` has a bit of `mask` (a process's reads of the blob, for keeping
// them resident); {0, 0} when there is none or the blob is malformed.
std::pair<size_t, size_t> prepacked_read_range(const void* bytes, size_t size, uint32_t checksum, uint32_t mask);

// One entry to write: `data` holds what parse_prepacked checks for its
// layout, n and k.
struct PrepackedEntry {
  std::string name;
  uint32_t layout = 0;
  uint64_t n = 0, k = 0;
  std::vector<char> data;
  uint32_t reads = 0;  // PrepackedView::reads
};

// The blob of `entries` (in this order) for the weights file whose header
// checksum is `checksum` (seamgen_prepack, seamgen_prefold).
std::string write_prepacked(const std::vector<PrepackedEntry>& entries, uint32_t checksum);

}  // namespace seamgen::weights
