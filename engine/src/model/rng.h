// seamgen — PCG32 (O'Neill's pcg32: 64-bit LCG state, XSH-RR output), the one
// random generator of the engine, so that results depend only on the seed.
#pragma once

#include <cstdint>

namespace seamgen {

class Pcg32 {
 public:
  // Seeding as in the reference pcg32_srandom_r(initstate, initseq).
  explicit Pcg32(uint64_t seed, uint64_t stream = 0x5eedULL) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next_u32();
    state_ += seed;
    next_u32();
  }
  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
  }
  // Uniform in [0, 1) with 53 random bits from two outputs (high word first).
  double next_double() {
    const uint64_t hi = next_u32() >> 5;   // 27 bits
    const uint64_t lo = next_u32() >> 6;   // 26 bits
    return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
  }

 private:
  uint64_t state_ = 0;
  uint64_t inc_ = 0;
};

}  // namespace seamgen
