// Counting every heap allocation of the program (the test binaries only): the executable
// replaces the global operator new/delete (every form) and interposes malloc, calloc, realloc,
// posix_memalign, aligned_alloc, memalign, valloc and pvalloc, forwarding to glibc. While a
// thread's counting is on, each call of that thread is counted by kind.
#pragma once

#include <cstddef>

namespace nfdi_test {

enum AllocKind { kMalloc, kCalloc, kRealloc, kPosixMemalign, kAlignedAlloc, kMemalign, kValloc,
                 kNew, kNewArray, kNewAligned, kFree, kDelete, kKinds };
extern const char* const kAllocKindNames[kKinds];

void set_counting(bool on);    // this thread
long count(int kind);          // all threads, since the last reset_counts
long total_allocations();      // every kind except kFree and kDelete
void reset_counts();

}  // namespace nfdi_test
