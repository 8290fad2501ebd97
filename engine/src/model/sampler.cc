// The sampler's draws (model/sampler.h): trainer/sampler.py, trainer/SAMPLING.md.
#include "model/sampler.h"

#include <algorithm>
#include <cmath>

#include "seams/seams.h"

namespace seamgen {

size_t argmax_first(const float* logits, size_t n) {
  size_t bi = 0;
  for (size_t i = 1; i < n; ++i)
    if (logits[i] > logits[bi]) bi = i;
  return bi;
}

size_t draw_categorical(const float* logits, size_t n, double temperature, double u01) {
  double m = -HUGE_VAL;
  for (size_t i = 0; i < n; ++i) m = std::max(m, static_cast<double>(logits[i]) / temperature);
  double S = 0.0;
  for (size_t i = 0; i < n; ++i) S += std::exp(static_cast<double>(logits[i]) / temperature - m);
  const double target = u01 * S;
  double acc = 0.0;
  for (size_t i = 0; i < n; ++i) {
    acc += std::exp(static_cast<double>(logits[i]) / temperature - m);
    if (target < acc) return i;
  }
  return n - 1;
}

size_t draw_grouped(const uint32_t* ids, const float* logits, size_t n, double temperature,
                    double u01, bool greedy, double eoc_bias, double eos_bias) {
  auto z = [&](size_t i) {
    double v = static_cast<double>(logits[i]);
    if (ids[i] == static_cast<uint32_t>(kEOC)) v += eoc_bias;
    else if (ids[i] == static_cast<uint32_t>(kEOS)) v += eos_bias;
    return v;
  };
  double m = -HUGE_VAL;
  for (size_t i = 0; i < n; ++i) m = std::max(m, z(i));
  // groups: each leading special token alone, then all vertices [nv, n);
  // one exp per candidate for the total and the vertex mass (the same sums)
  size_t nv = 0;
  while (nv < n && ids[nv] < static_cast<uint32_t>(kVertexToken)) ++nv;
  double tot = 0.0, mv = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double e = std::exp(z(i) - m);
    tot += e;
    if (i >= nv) mv += e;
  }
  double mass[3];
  size_t lo[3], hi[3], ng = 0;
  for (size_t i = 0; i < nv && ng < 2; ++i) {
    mass[ng] = std::exp(z(i) - m) / tot;
    lo[ng] = i;
    hi[ng] = i + 1;
    ++ng;
  }
  if (nv < n) {
    mass[ng] = mv / tot;
    lo[ng] = nv;
    hi[ng] = n;
    ++ng;
  }
  size_t g = 0;
  if (greedy) {
    for (size_t j = 1; j < ng; ++j)
      if (mass[j] > mass[g]) g = j;
    return lo[g] + argmax_first(logits + lo[g], hi[g] - lo[g]);
  }
  double w[3], S = 0.0;
  for (size_t j = 0; j < ng; ++j) {
    w[j] = mass[j] > 0 ? std::exp(std::log(mass[j]) / temperature) : 0.0;
    S += w[j];
  }
  const double target = u01 * S;
  double acc = 0.0;
  g = ng - 1;
  for (size_t j = 0; j < ng; ++j) {
    if (target < acc + w[j]) {
      g = j;
      break;
    }
    acc += w[j];
  }
  if (hi[g] - lo[g] == 1) return lo[g];
  double u2 = w[g] > 0 ? (target - acc) / w[g] : 0.0;
  u2 = std::min(std::max(u2, 0.0), std::nextafter(1.0, 0.0));
  return lo[g] + draw_categorical(logits + lo[g], hi[g] - lo[g], temperature, u2);
}

}  // namespace seamgen
