// seamgen CLI — the process heap, and the embedded model's hot bytes, on
// transparent huge pages.
#pragma once

#include <cstddef>

namespace seamgen::cli {

// Grows the main heap by `bytes` in one step, advises the kernel to back it
// with transparent huge pages (where /sys/kernel/mm/transparent_hugepage
// allows madvise), keeps blocks up to bytes / 2 on it and freed memory
// mapped. A cut's buffers then fault in 2 MiB at a time instead of 4 KiB.
// Call first thing in main; on failure nothing changes.
void reserve_huge_page_heap(size_t bytes);

// Puts the 2 MiB pages of the program's read-only data that [p, p + n)
// covers (whole pages inside its read-only segment; at either end only one
// the range fills two thirds of) on anonymous memory advised for huge
// pages, holding the same bytes, read from the program's file, at the same
// addresses, read-only. On this kind of machine (a VM) the first read of
// each 4 KiB page of a file mapping costs about a microsecond, so the ~900
// pages of weights a cut reads cost more than reading them into two huge
// pages at once. Only for the main program's own data (p must lie in it);
// returns the bytes moved, 0 when nothing changed (huge pages off, another
// mapping, any failure).
size_t keep_on_huge_pages(const void* p, size_t n);

}  // namespace seamgen::cli
