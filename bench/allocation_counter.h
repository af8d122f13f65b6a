// Counts heap allocations, so that a benchmark can report what its per-frame loop allocates.
// It interposes malloc, calloc and realloc (glibc: the executable's definitions take the place of
// libc's for every library, so operator new of the standard library and Simbody, and Eigen's
// aligned mallocs, are all counted) and forwards to glibc's own. Include it in exactly one
// benchmark source of an executable.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>

inline std::atomic<long> allocationCount{0};

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);

void* malloc(std::size_t n) noexcept {
  allocationCount.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  allocationCount.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  allocationCount.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
