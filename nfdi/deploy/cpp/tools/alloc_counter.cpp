#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
void* __libc_memalign(size_t, size_t);
}

namespace nfdi_test {

const char* const kAllocKindNames[kKinds] = {
    "malloc", "calloc", "realloc", "posix_memalign", "aligned_alloc", "memalign", "valloc",
    "operator new", "operator new[]", "aligned operator new", "free", "operator delete"};

namespace {
std::atomic<long> g_counts[kKinds];
thread_local bool t_counting = false;

inline void note(int kind) {
  if (t_counting) g_counts[kind].fetch_add(1, std::memory_order_relaxed);
}

void* aligned(size_t alignment, size_t size) {
  if (alignment < sizeof(void*)) alignment = sizeof(void*);
  return __libc_memalign(alignment, size);
}

void* must(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void set_counting(bool on) { t_counting = on; }
long count(int kind) { return g_counts[kind].load(); }
long total_allocations() {
  long t = 0;
  for (int k = 0; k < kFree; ++k) t += g_counts[k].load();
  return t;
}
void reset_counts() {
  for (auto& c : g_counts) c.store(0);
}

}  // namespace nfdi_test

using nfdi_test::note;

extern "C" {
void* malloc(size_t size) {
  note(nfdi_test::kMalloc);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  note(nfdi_test::kCalloc);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  note(nfdi_test::kRealloc);
  return __libc_realloc(p, size);
}
void free(void* p) {
  if (p) note(nfdi_test::kFree);
  __libc_free(p);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  note(nfdi_test::kPosixMemalign);
  void* p = nfdi_test::aligned(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(size_t alignment, size_t size) {
  note(nfdi_test::kAlignedAlloc);
  return nfdi_test::aligned(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  note(nfdi_test::kMemalign);
  return nfdi_test::aligned(alignment, size);
}
void* valloc(size_t size) {
  note(nfdi_test::kValloc);
  return nfdi_test::aligned(4096, size);
}
void* pvalloc(size_t size) {
  note(nfdi_test::kValloc);
  return nfdi_test::aligned(4096, (size + 4095) & ~size_t(4095));
}
}

void* operator new(size_t size) {
  note(nfdi_test::kNew);
  return nfdi_test::must(__libc_malloc(size ? size : 1));
}
void* operator new[](size_t size) {
  note(nfdi_test::kNewArray);
  return nfdi_test::must(__libc_malloc(size ? size : 1));
}
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  note(nfdi_test::kNew);
  return __libc_malloc(size ? size : 1);
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
  note(nfdi_test::kNewArray);
  return __libc_malloc(size ? size : 1);
}
void* operator new(size_t size, std::align_val_t a) {
  note(nfdi_test::kNewAligned);
  return nfdi_test::must(nfdi_test::aligned(static_cast<size_t>(a), size ? size : 1));
}
void* operator new[](size_t size, std::align_val_t a) {
  note(nfdi_test::kNewAligned);
  return nfdi_test::must(nfdi_test::aligned(static_cast<size_t>(a), size ? size : 1));
}
void* operator new(size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  note(nfdi_test::kNewAligned);
  return nfdi_test::aligned(static_cast<size_t>(a), size ? size : 1);
}
void* operator new[](size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  note(nfdi_test::kNewAligned);
  return nfdi_test::aligned(static_cast<size_t>(a), size ? size : 1);
}
void operator delete(void* p) noexcept {
  if (p) note(nfdi_test::kDelete);
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  if (p) note(nfdi_test::kDelete);
  __libc_free(p);
}
void operator delete(void* p, size_t) noexcept { operator delete(p); }
void operator delete[](void* p, size_t) noexcept { operator delete[](p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete[](p); }
void operator delete(void* p, std::align_val_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { operator delete[](p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { operator delete(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { operator delete[](p); }
