// Names, element sizes, CRC-32 and float conversions for the weights format.
#include <bit>
#include <cmath>
#include <cstring>

#include "seamgen/weights.h"

namespace seamgen::weights {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::ok: return "ok";
    case ErrorCode::io: return "io";
    case ErrorCode::empty_file: return "empty_file";
    case ErrorCode::bad_magic: return "bad_magic";
    case ErrorCode::unsupported_version: return "unsupported_version";
    case ErrorCode::bad_header: return "bad_header";
    case ErrorCode::truncated: return "truncated";
    case ErrorCode::trailing_bytes: return "trailing_bytes";
    case ErrorCode::bad_checksum: return "bad_checksum";
    case ErrorCode::malformed: return "malformed";
    case ErrorCode::unknown_metadata_type: return "unknown_metadata_type";
    case ErrorCode::unknown_dtype: return "unknown_dtype";
    case ErrorCode::duplicate_name: return "duplicate_name";
    case ErrorCode::offset_out_of_range: return "offset_out_of_range";
    case ErrorCode::misaligned: return "misaligned";
    case ErrorCode::size_mismatch: return "size_mismatch";
    case ErrorCode::overlapping_tensors: return "overlapping_tensors";
    case ErrorCode::missing_key: return "missing_key";
    case ErrorCode::wrong_type: return "wrong_type";
    case ErrorCode::missing_tensor: return "missing_tensor";
    case ErrorCode::wrong_dtype: return "wrong_dtype";
    case ErrorCode::wrong_shape: return "wrong_shape";
    case ErrorCode::no_data: return "no_data";
  }
  return "unknown";
}

const char* to_string(DType dtype) {
  switch (dtype) {
    case DType::f32: return "f32";
    case DType::f16: return "f16";
    case DType::bf16: return "bf16";
    case DType::i32: return "i32";
    case DType::i8: return "i8";
    case DType::u8: return "u8";
  }
  return "unknown";
}

size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::f32:
    case DType::i32: return 4;
    case DType::f16:
    case DType::bf16: return 2;
    case DType::i8:
    case DType::u8: return 1;
  }
  return 0;
}

const char* to_string(MetaType type) {
  switch (type) {
    case MetaType::string: return "string";
    case MetaType::i64: return "i64";
    case MetaType::f64: return "f64";
    case MetaType::boolean: return "bool";
    case MetaType::i64_array: return "i64[]";
    case MetaType::f64_array: return "f64[]";
    case MetaType::string_array: return "string[]";
  }
  return "unknown";
}

// CRC-32, reflected polynomial 0xEDB88320, eight bytes per step (slicing-by-8).
namespace {
struct CrcTables {
  uint32_t t[8][256];
};
constexpr CrcTables make_crc_tables() {
  CrcTables c{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t r = i;
    for (int k = 0; k < 8; ++k) r = (r >> 1) ^ (0xEDB88320u & (0u - (r & 1u)));
    c.t[0][i] = r;
  }
  for (uint32_t i = 0; i < 256; ++i)
    for (int k = 1; k < 8; ++k) c.t[k][i] = (c.t[k - 1][i] >> 8) ^ c.t[0][c.t[k - 1][i] & 0xff];
  return c;
}
constexpr CrcTables kCrc = make_crc_tables();
}  // namespace

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  const auto* p = static_cast<const uint8_t*>(data);
  const auto& t = kCrc.t;
  crc = ~crc;
  for (; size >= 8; p += 8, size -= 8) {
    uint64_t w;
    std::memcpy(&w, p, 8);
    w ^= crc;
    crc = t[7][w & 0xff] ^ t[6][(w >> 8) & 0xff] ^ t[5][(w >> 16) & 0xff] ^
          t[4][(w >> 24) & 0xff] ^ t[3][(w >> 32) & 0xff] ^ t[2][(w >> 40) & 0xff] ^
          t[1][(w >> 48) & 0xff] ^ t[0][w >> 56];
  }
  for (; size > 0; ++p, --size) crc = (crc >> 8) ^ t[0][(crc ^ *p) & 0xff];
  return ~crc;
}

float bf16_to_f32(uint16_t bits) { return std::bit_cast<float>(static_cast<uint32_t>(bits) << 16); }

uint16_t f32_to_bf16(float value) {
  uint32_t u = std::bit_cast<uint32_t>(value);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 0x0040u);  // quiet NaN
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<uint16_t>(u >> 16);
}

float f16_to_f32(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1fu;
  const uint32_t man = h & 0x3ffu;
  if (exp == 0) {
    const float f = std::ldexp(static_cast<float>(man), -24);  // zero or subnormal
    return sign ? -f : f;
  }
  if (exp == 31) return std::bit_cast<float>(sign | 0x7f800000u | (man << 13));
  return std::bit_cast<float>(sign | ((exp + 112) << 23) | (man << 13));
}

void bf16_to_f32(const uint16_t* src, float* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = bf16_to_f32(src[i]);
}

Status to_f32(const TensorView& tensor, std::span<float> dst) {
  const std::string name(tensor.name);
  if (!tensor.data)
    return Status(ErrorCode::no_data, "tensor " + name + " has no data: the file was opened metadata-only");
  if (dst.size() != static_cast<size_t>(tensor.numel()))
    return Status(ErrorCode::wrong_shape, "tensor " + name + " has " + std::to_string(tensor.numel()) +
                                              " elements, destination holds " + std::to_string(dst.size()));
  const size_t n = dst.size();
  switch (tensor.dtype) {
    case DType::f32:
      std::memcpy(dst.data(), tensor.data, n * sizeof(float));
      return {};
    case DType::bf16:
    case DType::f16: {
      const auto* p = static_cast<const uint8_t*>(tensor.data);
      const bool bf = tensor.dtype == DType::bf16;
      for (size_t i = 0; i < n; ++i) {
        uint16_t bits;
        std::memcpy(&bits, p + 2 * i, 2);
        dst[i] = bf ? bf16_to_f32(bits) : f16_to_f32(bits);
      }
      return {};
    }
    default:
      return Status(ErrorCode::wrong_dtype, "tensor " + name + " has dtype " + to_string(tensor.dtype) +
                                                ", expected a float dtype (f32, bf16, f16)");
  }
}

}  // namespace seamgen::weights
