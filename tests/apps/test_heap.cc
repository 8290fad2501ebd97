// The CLI's huge-page heap (apps/heap.cc): after reserve_huge_page_heap, the
// blocks a cut allocates come from the main heap, inside a range the kernel
// may back with 2 MiB pages, and freeing them keeps them mapped.
#include <catch2/catch.hpp>
#include <malloc.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <iostream>
#include <sstream>
#include <string>

#include "heap.h"

namespace {

std::string read_file(const char* path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The /proc/self/smaps entry of the mapping holding `p`: its lines after the
// address range, up to the next mapping.
std::string smaps_entry(const void* p) {
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  std::ifstream f("/proc/self/smaps");
  std::string line, entry;
  bool in = false;
  while (std::getline(f, line)) {
    uintptr_t lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find('-') < 16) {
      if (in) break;
      in = lo <= a && a < hi;
    }
    if (in) entry += line + "\n";
  }
  return entry;
}

}  // namespace

TEST_CASE("the CLI heap takes large blocks on huge-page advised memory", "[apps][heap]") {
  const std::string thp = read_file("/sys/kernel/mm/transparent_hugepage/enabled");
  if (thp.empty() || thp.find("[never]") != std::string::npos) {
    std::cout << "transparent huge pages are off on this machine: nothing to check\n";
    std::exit(4);
  }
  seamgen::cli::reserve_huge_page_heap(size_t(64) << 20);
  const uintptr_t heap_end = reinterpret_cast<uintptr_t>(sbrk(0));
  // 4 MiB: above glibc's default mmap threshold (128 KiB .. 32 MiB), so
  // without the call it would be a fresh mapping of its own.
  const size_t n = size_t(4) << 20;
  char* a = static_cast<char*>(std::malloc(n));
  REQUIRE(a != nullptr);
  std::memset(a, 1, n);
  const uintptr_t ua = reinterpret_cast<uintptr_t>(a);
  CHECK(ua + n <= heap_end);  // on the main heap, grown in one step before
  const std::string entry = smaps_entry(a + n / 2);
  INFO(entry);
  CHECK(entry.find("[heap]") != std::string::npos);
  CHECK(entry.find("hg") != std::string::npos);  // VmFlags: MADV_HUGEPAGE
  // Freed and taken again, the block is the same memory: no new pages.
  std::free(a);
  char* b = static_cast<char*>(std::malloc(n));
  CHECK(b == a);
  std::free(b);
  CHECK(reinterpret_cast<uintptr_t>(sbrk(0)) == heap_end);  // not trimmed
}

namespace {

// A "Key:   N kB" line of an smaps entry, in kB (-1 when absent).
long smaps_kb(const std::string& entry, const char* key) {
  const size_t at = entry.find(std::string("\n") + key + ":");
  return at == std::string::npos ? -1 : std::atol(entry.c_str() + at + std::strlen(key) + 2);
}

}  // namespace

// Run in a fresh process by the test below (this binary, run again on this
// hidden test's tag): the heap's top placed SEAMGEN_HEAP_BELOW bytes below a
// 2 MiB boundary, then reserve_huge_page_heap and a 3 MiB block written.
// Exit 0: every resident byte of the advised range is on huge pages; 1: not;
// 2, 3: no block, nothing advised.
TEST_CASE("heap child: the first advised huge page", "[.heap_child]") {
  const char* env = std::getenv("SEAMGEN_HEAP_BELOW");
  if (env == nullptr) return;
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t below = std::strtoul(env, nullptr, 10);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TOP_PAD, 0);
  // Where the top starts now, then a block up to `below` under the next boundary.
  const uintptr_t top = reinterpret_cast<uintptr_t>(std::malloc(16)) + 32;
  const uintptr_t target = ((top + kHuge) & ~(kHuge - 1)) - below;
  void* volatile pad = target > top + 64 ? std::malloc(target - top - 16) : nullptr;
  (void)pad;
  seamgen::cli::reserve_huge_page_heap(size_t(64) << 20);
  const size_t n = size_t(3) << 20;
  char* a = static_cast<char*>(std::malloc(n));
  if (a == nullptr) _exit(2);
  std::memset(a, 1, n);
  const std::string entry = smaps_entry(a + (kHuge - 4096));
  if (entry.find("hg") == std::string::npos) _exit(3);
  const long rss = smaps_kb(entry, "Rss"), huge = smaps_kb(entry, "AnonHugePages");
  std::fprintf(stderr, "top %lu KiB below: Rss %ld kB, AnonHugePages %ld kB\n", static_cast<unsigned long>(below >> 10),
               rss, huge);
  _exit(rss > 0 && huge >= 2048 && rss - huge <= 64 ? 0 : 1);
}

TEST_CASE("the CLI heap's first advised 2 MiB are one huge page wherever the heap top starts", "[apps][heap]") {
  // Where the heap's top started a little below a 2 MiB boundary (about one
  // process in eight, by address randomisation), reserve_huge_page_heap's
  // probe block wrote the top's header into the first advised huge page
  // before advising it, which left that page on 4 KiB pages for good: the
  // first 2 MiB of a cut's buffers then took ~500 faults. Each fresh
  // process here puts the top at another offset below a boundary first.
  const std::string thp = read_file("/sys/kernel/mm/transparent_hugepage/enabled");
  if (thp.empty() || thp.find("[never]") != std::string::npos) {
    std::cout << "transparent huge pages are off on this machine: nothing to check\n";
    std::exit(4);
  }
  for (unsigned long below : {8ul << 10, 64ul << 10, 128ul << 10, 200ul << 10, 250ul << 10, 1ul << 20}) {
    INFO("top " << (below >> 10) << " KiB below a 2 MiB boundary");
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      setenv("SEAMGEN_HEAP_BELOW", std::to_string(below).c_str(), 1);
      execl("/proc/self/exe", "test_heap", "[.heap_child]", static_cast<char*>(nullptr));
      _exit(5);
    }
    int st = 0;
    REQUIRE(waitpid(pid, &st, 0) == pid);
    REQUIRE(WIFEXITED(st));
    CHECK(WEXITSTATUS(st) == 0);
  }
}

// SEAMGEN_TEST_BLOB, 24 times over (about 6 MiB), in the test's read-only
// data: enough for whole 2 MiB pages inside it wherever the linker puts it.
#define SEAMGEN_STR2(x) #x
#define SEAMGEN_STR(x) SEAMGEN_STR2(x)
__asm__(
    ".pushsection .rodata.seamgen_test_blob, \"a\"\n"
    ".balign 64\n"
    "seamgen_test_blob_begin:\n"
    ".rept 24\n"
    ".incbin \"" SEAMGEN_TEST_BLOB "\"\n"
    ".endr\n"
    "seamgen_test_blob_end:\n"
    ".popsection\n");
extern "C" const char seamgen_test_blob_begin[];
extern "C" const char seamgen_test_blob_end[];

TEST_CASE("read-only data moved onto huge pages keeps its bytes and stays read-only", "[apps][heap]") {
  const std::string thp = read_file("/sys/kernel/mm/transparent_hugepage/enabled");
  const bool allowed = thp.find("[always]") != std::string::npos || thp.find("[madvise]") != std::string::npos;
  const char* p = seamgen_test_blob_begin;
  const size_t n = static_cast<size_t>(seamgen_test_blob_end - seamgen_test_blob_begin);
  std::ifstream f(SEAMGEN_TEST_BLOB, std::ios::binary);
  const std::string one((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  REQUIRE(one.size() * 24 == n);
  // Not the program's read-only data: a heap block, a null range.
  std::string writable(1 << 20, 'x');
  CHECK(seamgen::cli::keep_on_huge_pages(writable.data(), writable.size()) == 0);
  CHECK(seamgen::cli::keep_on_huge_pages(nullptr, 100) == 0);
  const std::string before = smaps_entry(p + n / 2);
  REQUIRE(before.find("test_heap") != std::string::npos);  // a mapping of the test's file
  const size_t moved = seamgen::cli::keep_on_huge_pages(p, n);
  if (!allowed) {
    CHECK(moved == 0);
    std::cout << "transparent huge pages are off on this machine: nothing moved\n";
    return;
  }
  // Whole 2 MiB pages, inside the range or just around it.
  CHECK(moved >= (size_t(2) << 20));
  CHECK(moved % (size_t(2) << 20) == 0);
  CHECK(moved <= n + (size_t(4) << 20));
  const std::string after = smaps_entry(p + n / 2);
  INFO(after);
  // Either the file's own 2 MiB folios on 2 MiB entries, or anonymous memory.
  if (after.find("test_heap") != std::string::npos)
    CHECK(smaps_kb(after, "FilePmdMapped") == static_cast<long>(moved >> 10));
  CHECK(after.find(" r--p ") != std::string::npos);  // still read-only
  CHECK(after.find("hg") != std::string::npos);      // advised for huge pages
  for (size_t i = 0; i < 24; ++i) CHECK(std::memcmp(p + i * one.size(), one.data(), one.size()) == 0);
}

TEST_CASE("a file's range on its page cache's 2 MiB folios keeps its bytes", "[apps][heap]") {
  const std::string thp = read_file("/sys/kernel/mm/transparent_hugepage/enabled");
  const bool allowed = thp.find("[always]") != std::string::npos || thp.find("[madvise]") != std::string::npos;
  // 8 MiB of varied bytes in a file next to the test (the build's file
  // system), written back to the disk so that its page cache can be dropped.
  constexpr size_t kHuge = size_t(2) << 20, kFile = 4 * kHuge;
  std::string bytes(kFile, '\0');
  uint64_t x = 0x9E3779B97F4A7C15ull;
  for (char& c : bytes) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    c = static_cast<char>(x);
  }
  const std::string path = "test_heap_file_" + std::to_string(getpid()) + ".bin";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0600);
  REQUIRE(fd >= 0);
  REQUIRE(write(fd, bytes.data(), kFile) == static_cast<ssize_t>(kFile));
  REQUIRE(fsync(fd) == 0);
  unlink(path.c_str());
  // Its middle 4 MiB mapped read-only at a 2 MiB-aligned address, read once
  // through 4 KiB entries (as exec's read-ahead leaves a program's file).
  const size_t len = 2 * kHuge;
  const off_t at_file = static_cast<off_t>(kHuge);
  char* raw = static_cast<char*>(mmap(nullptr, len + kHuge, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  REQUIRE(raw != MAP_FAILED);
  char* lo = reinterpret_cast<char*>((reinterpret_cast<uintptr_t>(raw) + kHuge - 1) & ~(uintptr_t(kHuge) - 1));
  REQUIRE(mmap(lo, len, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, at_file) == lo);
  CHECK(std::memcmp(lo, bytes.data() + at_file, len) == 0);
  const uintptr_t a = reinterpret_cast<uintptr_t>(lo);
  // Not 2 MiB-aligned: nothing changes.
  CHECK_FALSE(seamgen::cli::map_file_range_on_huge_pages(fd, at_file + 4096, a, len));
  CHECK_FALSE(seamgen::cli::map_file_range_on_huge_pages(fd, at_file, a + 4096, len - kHuge));
  const bool can = allowed && seamgen::cli::page_cache_has_huge_folios(fd);
  const bool mapped = seamgen::cli::map_file_range_on_huge_pages(fd, at_file, a, len);
  const std::string entry = smaps_entry(lo + len / 2);
  INFO(entry);
  CHECK(mapped == can);  // where the kernel's page cache has 2 MiB folios, it maps them
  if (mapped) CHECK(smaps_kb(entry, "FilePmdMapped") == static_cast<long>(len >> 10));
  CHECK(entry.find(" r--p ") != std::string::npos);
  CHECK(std::memcmp(lo, bytes.data() + at_file, len) == 0);
  // A second mapping of the range, as the next process would make, finds
  // the 2 MiB folios at once.
  if (mapped) {
    CHECK(munmap(lo, len) == 0);
    REQUIRE(mmap(lo, len, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, at_file) == lo);
    CHECK(seamgen::cli::map_file_range_on_huge_pages(fd, at_file, a, len));
    CHECK(smaps_kb(smaps_entry(lo + len / 2), "FilePmdMapped") == static_cast<long>(len >> 10));
    CHECK(std::memcmp(lo, bytes.data() + at_file, len) == 0);
  }
  std::cout << (can ? "" : "this kernel's page cache has no 2 MiB folios here: ") << "range on 2 MiB entries: " << mapped
            << "\n";
  munmap(raw, len + kHuge);
  close(fd);
}
