// The CLI's heap on transparent huge pages (see heap.h).
#include "heap.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace seamgen::cli {

void reserve_huge_page_heap(size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  constexpr size_t kProbe = size_t(256) << 10;
  // Blocks up to bytes / 2 come from the main heap (not a fresh mmap each),
  // freed memory stays mapped for the next block, all threads share that
  // heap, and it grows by `bytes` at once so that one call advises it all.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(bytes / 2)) == 0) return;
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(bytes));
  mallopt(M_TOP_PAD, static_cast<int>(bytes));
  mallopt(M_ARENA_MAX, 1);
  // More than the heap's top holds: it grows by kProbe + bytes. Freed, the
  // block joins the top again, so the top starts at `probe`. Where malloc
  // is not glibc's on the brk heap (a sanitizer's allocator), nothing grew:
  // nothing is advised.
  const uintptr_t before = reinterpret_cast<uintptr_t>(sbrk(0));
  void* volatile probe = std::malloc(kProbe);
  if (probe == nullptr) return;
  const uintptr_t start = reinterpret_cast<uintptr_t>(probe);
  std::free(probe);
  const uintptr_t end = reinterpret_cast<uintptr_t>(sbrk(0));
  if (start >= end || end - start < bytes || start + kHuge < before) return;
  const uintptr_t lo = (start + kHuge - 1) & ~(kHuge - 1), hi = end & ~(kHuge - 1);
  if (hi <= lo || madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE) != 0) return;
  // Only whole aligned 2 MiB pages can be huge: a block that is never freed
  // takes the top up to the first one, so the next blocks start there. Its
  // pages are never touched beyond its header.
  if (lo - start > 64) {
    void* volatile filler = std::malloc(lo - start - 2 * sizeof(size_t));
    (void)filler;
  }
}

}  // namespace seamgen::cli
