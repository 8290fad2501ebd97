// Reading tensors of the trainer's golden files (weights-format files written
// by trainer/golden.py and trainer/golden_default.py) in the engine tests.
// Each helper REQUIREs the tensor to exist with the stated dtype.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "seamgen/weights.h"

namespace golden_tensors {

namespace wf = seamgen::weights;

// An f32 tensor as floats.
inline std::vector<float> f32(const wf::WeightsFile& file, const std::string& name) {
  auto t = file.tensor(name);
  INFO(name);
  REQUIRE(t.ok());
  REQUIRE(t->dtype == wf::DType::f32);
  std::vector<float> v(t->numel());
  REQUIRE(wf::to_f32(*t, v).ok());
  return v;
}

// An i32 tensor as ints.
inline std::vector<int> i32(const wf::WeightsFile& file, const std::string& name) {
  auto t = file.tensor(name);
  INFO(name);
  REQUIRE(t.ok());
  REQUIRE(t->dtype == wf::DType::i32);
  const int32_t* p = static_cast<const int32_t*>(t->data);
  return std::vector<int>(p, p + t->numel());
}

}  // namespace golden_tensors
