#pragma once
// Process-wide glibc malloc settings for programs that run Ipopt in a loop.
//
// Each Ipopt solve builds and frees a MUMPS instance and its work arrays (a few
// hundred KiB to MiB). With glibc's defaults those come from fresh mmap()s or a
// heap top that is trimmed after every solve, so each solve pays page faults and
// brk/munmap system calls again, which are expensive on these VMs. Keeping freed
// memory (trim threshold), growing the heap in larger steps (top pad) and serving
// blocks up to 32 MiB from the heap (mmap threshold) cuts an Ipopt component solve
// from 6.4-10 ms to about 4.5 ms here, for about 2.5 MiB more resident memory
// (docs/performance.md). The fast path allocates nothing per tick and is unaffected.
namespace fleet {

/// Applies the settings; a MALLOC_TOP_PAD_, MALLOC_TRIM_THRESHOLD_ or
/// MALLOC_MMAP_THRESHOLD_ set in the environment wins over its setting here.
/// FLEET_MALLOC=default skips them all (to measure glibc's defaults). Call first
/// thing in main(), before threads start.
void configure_allocator();

}  // namespace fleet
