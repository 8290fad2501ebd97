// kernels/src/hwy_runtime.cc against Highway's own runtime library: the
// targets it reports on this CPU equal libhwy.so's (loaded here with
// dlopen, only for the comparison), masked to the targets seamgen compiles;
// forcing a target for a test and back; aligned allocations.
#include <dlfcn.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include <hwy/aligned_allocator.h>
#include <hwy/targets.h>

#include "seamgen/kernels/kernels.h"

namespace {

std::string names(int64_t bits) {
  std::string s;
  for (int64_t b = bits; b != 0; b &= b - 1) s += std::string(s.empty() ? "" : " ") + hwy::TargetName(b & -b);
  return s;
}

}  // namespace

TEST_CASE("hwy runtime: the targets seamgen reports are libhwy's own, on this CPU", "[kernels][hwy]") {
  void* lib = dlopen("libhwy.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    std::printf("SKIPPED: libhwy.so.1 not loadable (%s)\n", dlerror());
    std::fflush(stdout);
    std::exit(4);
  }
  using Fn = int64_t (*)();
  const auto theirs_fn = reinterpret_cast<Fn>(dlsym(lib, "_ZN3hwy16SupportedTargetsEv"));
  REQUIRE(theirs_fn != nullptr);
  const int64_t mask = HWY_TARGETS & ~(HWY_SCALAR | HWY_EMU128);  // the fallbacks are always there
  const int64_t ours = hwy::SupportedTargets() & mask, theirs = theirs_fn() & mask;
  INFO("seamgen: " << names(ours) << "; libhwy: " << names(theirs));
  std::printf("compiled SIMD targets this CPU runs: %s (libhwy: %s)\n", names(ours).c_str(), names(theirs).c_str());
  CHECK(ours == theirs);
  CHECK((hwy::SupportedTargets() & HWY_SCALAR) != 0);
  dlclose(lib);
}

TEST_CASE("hwy runtime: a target forced for tests, then the best again", "[kernels][hwy]") {
  namespace kt = seamgen::kernels::testing;
  const auto targets = kt::supported_targets();
  REQUIRE(!targets.empty());
  const std::string best = seamgen::kernels::simd_target();
  CHECK(best == kt::target_name(targets.front()));
  for (int64_t t : targets) {
    kt::force_target(t);
    CHECK(std::string(seamgen::kernels::simd_target()) == kt::target_name(t));
  }
  kt::force_target(0);
  CHECK(std::string(seamgen::kernels::simd_target()) == best);
}

TEST_CASE("hwy runtime: aligned allocations", "[kernels][hwy]") {
  for (size_t n : {size_t{0}, size_t{1}, size_t{63}, size_t{64}, size_t{1} << 20}) {
    auto p = hwy::AllocateAligned<float>(n);
    REQUIRE(p != nullptr);
    CHECK(reinterpret_cast<uintptr_t>(p.get()) % HWY_ALIGNMENT == 0);
    if (n) std::memset(p.get(), 0x5a, n * sizeof(float));
  }
  // With the caller's allocator: it gets the whole block back.
  struct Count {
    int allocs = 0, frees = 0;
  } count;
  auto alloc = [](void* o, size_t bytes) -> void* {
    ++static_cast<Count*>(o)->allocs;
    return std::malloc(bytes);
  };
  auto release = [](void* o, void* p) {
    ++static_cast<Count*>(o)->frees;
    std::free(p);
  };
  void* p = hwy::AllocateAlignedBytes(100, alloc, &count);
  REQUIRE(p != nullptr);
  CHECK(reinterpret_cast<uintptr_t>(p) % HWY_ALIGNMENT == 0);
  hwy::FreeAlignedBytes(p, release, &count);
  CHECK(count.allocs == 1);
  CHECK(count.frees == 1);
  hwy::FreeAlignedBytes(nullptr, release, &count);  // no effect
  CHECK(count.frees == 1);
}
