// The CLI's heap on transparent huge pages (see heap.h).
#include "heap.h"

#include <fcntl.h>
#include <link.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/statfs.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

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
  // The probe wrote the top's header just past itself before any advice: a
  // huge page holding a page already touched stays 4 KiB pages for good
  // (its page table exists), so the advice starts after that page.
  const uintptr_t past_touched = ((start + kProbe + 64) | 4095) + 1;  // the end of that 4 KiB page
  const uintptr_t lo = (past_touched + kHuge - 1) & ~(kHuge - 1), hi = end & ~(kHuge - 1);
  if (hi <= lo || madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE) != 0) return;
  // Only whole aligned 2 MiB pages can be huge: a block that is never freed
  // takes the top up to the first one, so the next blocks start there. Its
  // pages are never touched beyond its header.
  if (lo - start > 64) {
    void* volatile filler = std::malloc(lo - start - 2 * sizeof(size_t));
    (void)filler;
  }
}

namespace {

constexpr uintptr_t kHugePage = uintptr_t(2) << 20;

// The main program's PT_LOAD segment holding an address.
struct Segment {
  uintptr_t addr = 0;   // where its file bytes start in memory
  uintptr_t bytes = 0;  // its file bytes
  off_t offset = 0;     // ... and where they start in the file
  bool read_only = false;
  bool found = false;
};

bool huge_pages_allowed() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  const std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return s.find("[always]") != std::string::npos || s.find("[madvise]") != std::string::npos;
}

// The KiB of file pages this process maps with 2 MiB entries
// (/proc/self/smaps_rollup; -1 where it cannot be read).
long file_pmd_mapped_kb() {
  std::ifstream f("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("FilePmdMapped:", 0) == 0) return std::atol(line.c_str() + 14);
  return -1;
}

// A 2 MiB-aligned anonymous block of `len` bytes at a fresh address, with
// protection prot (nullptr on failure).
void* aligned_block(size_t len, int prot) {
  void* raw = mmap(nullptr, len + kHugePage, prot, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const uintptr_t r = reinterpret_cast<uintptr_t>(raw), block = (r + kHugePage - 1) & ~(kHugePage - 1);
  if (block > r) munmap(raw, block - r);
  if (r + kHugePage > block) munmap(reinterpret_cast<void*>(block + len), r + kHugePage - block);
  return reinterpret_cast<void*>(block);
}

}  // namespace

bool page_cache_has_huge_folios(int fd) {
  struct statfs fs;
  struct utsname u;
  if (fstatfs(fd, &fs) != 0 || uname(&u) != 0) return false;
  int major = 0, minor = 0;
  if (std::sscanf(u.release, "%d.%d", &major, &minor) != 2) return false;
  const int version = major * 1000 + minor;
  constexpr long kExt4 = 0xEF53, kXfs = 0x58465342;
  return (fs.f_type == kExt4 && version >= 6016) || (fs.f_type == kXfs && version >= 5018);
}

// The file is mapped at a fresh address first and moved over the range only
// once all of it is on 2 MiB entries. Where the page cache holds the bytes
// in smaller folios, this process's entries for the range are dropped (it
// is read again from the page cache when next read: it was never written),
// then the folios (where no other process maps them), and it tries again.
bool map_file_range_on_huge_pages(int fd, off_t file_at, uintptr_t lo, size_t len) {
  constexpr int kPopulateRead = 22;  // MADV_POPULATE_READ, Linux 5.14
  if (lo % kHugePage != 0 || len % kHugePage != 0 || file_at % static_cast<off_t>(kHugePage) != 0 ||
      !page_cache_has_huge_folios(fd))
    return false;
  const auto try_map = [&] {
    void* block = aligned_block(len, PROT_NONE);
    if (block == nullptr) return false;
    const long before = file_pmd_mapped_kb();
    const bool huge = before >= 0 && mmap(block, len, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, file_at) == block &&
                      madvise(block, len, MADV_HUGEPAGE) == 0 && madvise(block, len, kPopulateRead) == 0 &&
                      file_pmd_mapped_kb() - before >= static_cast<long>(len >> 10) &&
                      mremap(block, len, len, MREMAP_MAYMOVE | MREMAP_FIXED, reinterpret_cast<void*>(lo)) != MAP_FAILED;
    if (!huge) munmap(block, len);
    return huge;
  };
  if (try_map()) return true;
  madvise(reinterpret_cast<void*>(lo), len, MADV_DONTNEED);
  posix_fadvise(fd, file_at, static_cast<off_t>(len), POSIX_FADV_DONTNEED);
  return try_map();
}

size_t keep_on_huge_pages(const void* p, size_t n) {
  if (p == nullptr || n == 0 || !huge_pages_allowed()) return 0;
  struct Query {
    uintptr_t at;
    Segment seg;
  } q{reinterpret_cast<uintptr_t>(p), {}};
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        auto* q = static_cast<Query*>(data);
        // The main program comes first and has no name.
        const bool main_program = info->dlpi_name == nullptr || info->dlpi_name[0] == '\0';
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_LOAD) continue;
          const uintptr_t a = info->dlpi_addr + ph.p_vaddr;
          if (q->at < a || q->at >= a + ph.p_filesz) continue;
          q->seg = {a, ph.p_filesz, static_cast<off_t>(ph.p_offset), ph.p_flags == PF_R && main_program, true};
          return 1;
        }
        return 0;
      },
      &q);
  const Segment& s = q.seg;
  if (!s.found || !s.read_only || q.at + n > s.addr + s.bytes) return 0;
  const uintptr_t seg_lo = (s.addr + 4095) & ~uintptr_t(4095), seg_hi = (s.addr + s.bytes) & ~uintptr_t(4095);
  const uintptr_t end = q.at + n;
  const int fd = open("/proc/self/exe", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  // The page cache's own 2 MiB folios: every 2 MiB page the range touches
  // inside the segment (the rest of such a page is the program's data too,
  // and mapping it costs nothing more).
  {
    const uintptr_t lo = std::max(q.at & ~(kHugePage - 1), (seg_lo + kHugePage - 1) & ~(kHugePage - 1));
    const uintptr_t hi = std::min((end + kHugePage - 1) & ~(kHugePage - 1), seg_hi & ~(kHugePage - 1));
    if (hi > lo && map_file_range_on_huge_pages(fd, s.offset + static_cast<off_t>(lo - s.addr), lo, hi - lo)) {
      close(fd);
      return hi - lo;
    }
  }
  // Else a copy. Whole huge pages only (a partial one would be 4 KiB pages,
  // each a fault), inside the segment, and at each end only if the range
  // fills at least two thirds of it: reading a huge page costs about as much
  // as the first reads of two thirds of its 4 KiB pages.
  uintptr_t lo = q.at & ~(kHugePage - 1), hi = (end + kHugePage - 1) & ~(kHugePage - 1);
  if (lo < seg_lo || 3 * (std::min(end, lo + kHugePage) - q.at) < 2 * kHugePage) lo += kHugePage;
  if (hi > seg_hi || 3 * (end - std::max(q.at, hi - kHugePage)) < 2 * kHugePage) hi -= kHugePage;
  if (hi <= lo) {
    close(fd);
    return 0;
  }
  const size_t len = hi - lo;
  const off_t file_at = s.offset + static_cast<off_t>(lo - s.addr);
  // A 2 MiB-aligned anonymous block, filled from the file, then moved over
  // the range in one step (mremap replaces the old pages atomically).
  void* b = aligned_block(len, PROT_READ | PROT_WRITE);
  if (b == nullptr) {
    close(fd);
    return 0;
  }
  auto give_up = [&] {
    munmap(b, len);
    return size_t{0};
  };
  if (madvise(b, len, MADV_HUGEPAGE) != 0) {
    close(fd);
    return give_up();
  }
  size_t got = 0;
  while (got < len) {
    const ssize_t k = pread(fd, static_cast<char*>(b) + got, len - got, file_at + static_cast<off_t>(got));
    if (k <= 0) break;
    got += static_cast<size_t>(k);
  }
  close(fd);
  // The same bytes as the mapping they replace (the file of a running
  // program cannot be written; its first and last bytes of the range are
  // compared all the same).
  const auto* old = reinterpret_cast<const char*>(lo);
  if (got != len || std::memcmp(b, old, 64) != 0 || std::memcmp(static_cast<char*>(b) + len - 64, old + len - 64, 64) != 0)
    return give_up();
  if (mprotect(b, len, PROT_READ) != 0) return give_up();
  if (mremap(b, len, len, MREMAP_MAYMOVE | MREMAP_FIXED, reinterpret_cast<void*>(lo)) == MAP_FAILED) return give_up();
  return len;
}

}  // namespace seamgen::cli
