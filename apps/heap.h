// seamgen CLI — the process heap on transparent huge pages.
#pragma once

#include <cstddef>

namespace seamgen::cli {

// Grows the main heap by `bytes` in one step, advises the kernel to back it
// with transparent huge pages (where /sys/kernel/mm/transparent_hugepage
// allows madvise), keeps blocks up to bytes / 2 on it and freed memory
// mapped. A cut's buffers then fault in 2 MiB at a time instead of 4 KiB.
// Call first thing in main; on failure nothing changes.
void reserve_huge_page_heap(size_t bytes);

}  // namespace seamgen::cli
