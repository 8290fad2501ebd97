// Self-timed measurements shared by the benchmark check modes
// (bench_kernels --seamgen_speedup_check, bench_engine
// --seamgen_decode_check): thread CPU time, batches calibrated to a length,
// medians. Header-only, for the bench executables.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <ctime>
#include <functional>
#include <vector>

namespace seamgen_bench {

// Thread CPU time, so that time-slicing on a shared machine does not count.
inline double thread_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double seconds_per_call(const std::function<void()>& fn, size_t iters) {
  const double t0 = thread_seconds();
  for (size_t i = 0; i < iters; ++i) {
    fn();
    benchmark::ClobberMemory();
  }
  return (thread_seconds() - t0) / static_cast<double>(iters);
}

// Iterations so that one batch takes about aim × target_s.
inline size_t calibrate(const std::function<void()>& fn, double target_s, double aim = 1.0) {
  size_t iters = 1;
  for (;;) {
    const double t = seconds_per_call(fn, iters) * static_cast<double>(iters);
    if (t >= target_s / 4 || iters >= (size_t{1} << 26))
      return std::max<size_t>(1, static_cast<size_t>(std::ceil(static_cast<double>(iters) * aim * target_s /
                                                               std::max(t, 1e-9))));
    iters *= 4;
  }
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace seamgen_bench
