// seamgen — the sampler's draws (trainer/sampler.py, trainer/SAMPLING.md):
// which allowed candidate a decoder step takes, from its logits.
#pragma once

#include <cstddef>
#include <cstdint>

namespace seamgen {

// Chosen index into logits[0..n) by trainer/SAMPLING.md: greedy = first
// maximum; sampled = inverse CDF of softmax(logits / temperature) in float64
// with the uniform u01.
size_t argmax_first(const float* logits, size_t n);
size_t draw_categorical(const float* logits, size_t n, double temperature, double u01);
// Grouped stop decision over the allowed candidate ids (ascending; [EOC] = 0,
// [EOS] = 1 come first): trainer/sampler.py draw_grouped. u01 is ignored
// when greedy.
size_t draw_grouped(const uint32_t* ids, const float* logits, size_t n, double temperature,
                    double u01, bool greedy, double eoc_bias, double eos_bias);

}  // namespace seamgen
