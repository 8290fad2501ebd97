// seamgen CLI — the process heap, and the embedded model's hot bytes, on
// transparent huge pages.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>

namespace seamgen::cli {

// Grows the main heap by `bytes` in one step, advises the kernel to back it
// with transparent huge pages (where /sys/kernel/mm/transparent_hugepage
// allows madvise), keeps blocks up to bytes / 2 on it and freed memory
// mapped. A cut's buffers then fault in 2 MiB at a time instead of 4 KiB.
// Call first thing in main; on failure nothing changes.
void reserve_huge_page_heap(size_t bytes);

// Puts the program's read-only data [p, p + n) on 2 MiB page-table entries,
// the same bytes at the same addresses, read-only: every 2 MiB page the
// range touches inside its segment onto the page cache's own 2 MiB folios
// of the program's file, where map_file_range_on_huge_pages can map them;
// otherwise the whole 2 MiB pages inside the segment that it covers (at
// either end only one the range fills two thirds of) onto anonymous memory
// advised for huge pages, read from the file. On this kind of machine (a VM)
// the first read of each 4 KiB page of a file mapping costs about a
// microsecond, so the ~1,800 pages of weights a cut reads cost more than
// four huge pages. Only for the main program's own data (p must lie in it);
// returns the bytes on huge pages now, 0 when nothing changed (huge pages
// off, another mapping, any failure).
size_t keep_on_huge_pages(const void* p, size_t n);

// Whether the page cache of fd's file system, on this kernel, holds a file
// read through a mapping advised for huge pages in 2 MiB folios (ext4 from
// Linux 6.16, XFS from 5.18). Elsewhere only a copy puts file bytes on huge
// pages.
bool page_cache_has_huge_folios(int fd);

// Maps [lo, lo + len), a private read-only mapping of fd from file_at that
// was never written (all three 2 MiB-aligned), with 2 MiB entries onto the
// page cache's own 2 MiB folios of the file: nothing copied, nothing zeroed,
// and later processes find the folios so. The page cache holds a file in
// 2 MiB folios where it read it through a mapping advised for huge pages;
// where it holds these bytes in smaller folios (read by exec's read-ahead,
// written by a linker or `cp`), they are dropped once, where no process maps
// them, and read again that way. True when all of the range is on 2 MiB
// entries; otherwise the range maps the same bytes as before.
bool map_file_range_on_huge_pages(int fd, off_t file_at, uintptr_t lo, size_t len);

}  // namespace seamgen::cli
