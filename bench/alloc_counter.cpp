// Counts heap allocations at their source: this program's malloc, calloc, realloc, aligned_alloc and
// posix_memalign wrap glibc's. Every
// operator new and every Eigen heap buffer goes through malloc, so one counter sees them all, ours and
// Pinocchio's alike. Not built with sanitizers, which own malloc themselves.

#include "suite.hpp"

#if defined(UNIDYN_BENCH_COUNT_ALLOCATIONS)
#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<std::int64_t> g_allocations{0};
}

extern "C" {
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
// libstdc++'s over-aligned operator new calls aligned_alloc
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(alignment, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}

std::int64_t unidyn::bench::allocationCount() { return g_allocations.load(std::memory_order_relaxed); }
#else
std::int64_t unidyn::bench::allocationCount() { return -1; }
#endif
