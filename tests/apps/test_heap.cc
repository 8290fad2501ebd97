// The CLI's huge-page heap (apps/heap.cc): after reserve_huge_page_heap, the
// blocks a cut allocates come from the main heap, inside a range the kernel
// may back with 2 MiB pages, and freeing them keeps them mapped.
#include <catch2/catch.hpp>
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
  CHECK(after.find("test_heap") == std::string::npos);  // anonymous now
  CHECK(after.find(" r--p ") != std::string::npos);     // still read-only
  CHECK(after.find("hg") != std::string::npos);         // advised for huge pages
  for (size_t i = 0; i < 24; ++i) CHECK(std::memcmp(p + i * one.size(), one.data(), one.size()) == 0);
}
