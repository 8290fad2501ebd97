// The five functions of Highway's runtime library (libhwy.so) that the
// kernels' dynamic dispatch and aligned allocations call, defined here so
// that seamgen does not link libhwy.so: its static initialiser measures the
// timer resolution in every process that loads it (about 4 ms here, a
// quarter of a small `seamgen cut`), for a timer seamgen never uses.
//
// SupportedTargets() reports a compiled target only when the CPU (and the
// OS, for the AVX and AVX-512 register state: libgcc's
// __builtin_cpu_supports checks both) has every instruction-set extension
// Highway compiles that target with (HWY_TARGET_STR_* of
// hwy/ops/set_macros-inl.h), so a dispatched kernel never meets an
// instruction the CPU lacks. tests/kernels/test_hwy_runtime.cc compares the
// result with libhwy's own on the machine it runs on. libseamgen hides these
// symbols (--exclude-libs), so a host process that also loads libhwy keeps
// its own.
#include <hwy/aligned_allocator.h>
#include <hwy/targets.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>

namespace hwy {
namespace {

std::atomic<int64_t> g_targets_for_test{0};

int64_t detected_targets() {
  int64_t bits = HWY_SCALAR | HWY_EMU128;  // always available
#if HWY_ARCH_X86
  __builtin_cpu_init();
  const bool ssse3 = __builtin_cpu_supports("sse2") && __builtin_cpu_supports("ssse3");
  const bool sse4 = ssse3 && __builtin_cpu_supports("sse4.1") && __builtin_cpu_supports("sse4.2") &&
                    __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("aes");
  const bool avx2 = sse4 && __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
                    __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
                    __builtin_cpu_supports("fma") && __builtin_cpu_supports("f16c");
  const bool avx3 = avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                    __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
  const bool avx3_dl = avx3 && __builtin_cpu_supports("vpclmulqdq") && __builtin_cpu_supports("avx512vbmi") &&
                       __builtin_cpu_supports("avx512vbmi2") && __builtin_cpu_supports("vaes") &&
                       __builtin_cpu_supports("avxvnni") && __builtin_cpu_supports("avx512bitalg") &&
                       __builtin_cpu_supports("avx512vpopcntdq");
  if (ssse3) bits |= HWY_SSSE3;
  if (sse4) bits |= HWY_SSE4;
  if (avx2) bits |= HWY_AVX2;
  if (avx3) bits |= HWY_AVX3;
  if (avx3_dl) bits |= HWY_AVX3_DL;
#endif
  return bits;
}

}  // namespace

int64_t SupportedTargets() {
  static const int64_t detected = detected_targets();
  const int64_t for_test = g_targets_for_test.load();
  return for_test != 0 ? for_test : detected;
}

void SetSupportedTargetsForTest(int64_t targets) {
  g_targets_for_test.store(targets);
  GetChosenTarget().DeInit();  // the next dispatch chooses again
}

ChosenTarget& GetChosenTarget() {
  static ChosenTarget chosen;
  return chosen;
}

// The allocation holds the pointer malloc (or alloc_ptr) gave just before
// the HWY_ALIGNMENT-aligned payload it returns.
void* AllocateAlignedBytes(size_t payload_size, AllocPtr alloc_ptr, void* opaque_ptr) {
  const size_t extra = HWY_ALIGNMENT + sizeof(void*);
  if (payload_size > SIZE_MAX - extra) return nullptr;
  const size_t total = payload_size + extra;
  void* raw = alloc_ptr ? alloc_ptr(opaque_ptr, total) : std::malloc(total);
  if (!raw) return nullptr;
  const uintptr_t at = (reinterpret_cast<uintptr_t>(raw) + sizeof(void*) + HWY_ALIGNMENT - 1) &
                       ~static_cast<uintptr_t>(HWY_ALIGNMENT - 1);
  reinterpret_cast<void**>(at)[-1] = raw;
  return reinterpret_cast<void*>(at);
}

void FreeAlignedBytes(const void* aligned_pointer, FreePtr free_ptr, void* opaque_ptr) {
  if (!aligned_pointer) return;
  void* raw = reinterpret_cast<void* const*>(aligned_pointer)[-1];
  if (free_ptr) free_ptr(opaque_ptr, raw);
  else std::free(raw);
}

}  // namespace hwy
