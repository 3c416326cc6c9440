#pragma once
// Large work arrays (internal): reserved in one go, backed by transparent huge pages where the
// system offers them and populated by one call instead of one page fault per 4 KB page. A fleet
// of 1,000 crossing robots gives a timing network of 5 M nodes, and first touching its arrays
// page by page costs more than solving it: on this project's benchmark machine (a virtual machine)
// a fault costs about 11 µs, so 400 MB take 1.4 s to touch, against 0.05 s with huge pages and one
// populate call (docs/BENCHMARKS.md, "Scale"). Elsewhere (another system, or a kernel without
// MADV_POPULATE_WRITE, Linux < 5.14) the advice is ignored and the arrays behave as usual.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cpsm::detail {

/// Advises the kernel that [data, data + bytes) is a large array, to be written in full now
/// (`populate`) or as it grows.
inline void advise_large(void* data, std::size_t bytes, bool populate = true) {
#if defined(__linux__)
  constexpr std::size_t kLarge = std::size_t{4} << 20;  // below this, faults cost little
  if (bytes < kLarge) return;
  constexpr std::uintptr_t kPage = 4096;
  const std::uintptr_t from = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
  const std::uintptr_t to = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
  if (to <= from) return;
#ifdef MADV_HUGEPAGE
  (void)madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
#endif
#ifndef MADV_POPULATE_WRITE
  constexpr int MADV_POPULATE_WRITE = 23;  // Linux 5.14; older kernels answer EINVAL
#endif
  if (populate) (void)madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
  (void)populate;
#endif
}

/// v.reserve(n), and the new storage advised as above when it is large: populated when it is
/// about to be filled (`populate`), else touched as it grows. Storage already there (a recycled
/// array) is left alone: it has been touched.
template <class T, class A>
void reserve_large(std::vector<T, A>& v, std::size_t n, bool populate = true) {
  if (v.capacity() >= n) return;
  if (populate || v.empty()) {
    v.reserve(n);
    advise_large(v.data(), v.capacity() * sizeof(T), populate);
    return;
  }
  // Growing: new storage advised before the old contents are copied into it.
  std::vector<T, A> grown;
  grown.reserve(n);
  advise_large(grown.data(), grown.capacity() * sizeof(T), false);
  grown.insert(grown.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  v.swap(grown);
}

/// Starts loading the cache line of p, to be read (or written) soon: a hint, for loops whose
/// loads are scattered over a large network (nothing where the compiler has no such builtin).
inline void prefetch(const void* p) {
#if defined(__GNUC__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}
inline void prefetch_write(const void* p) {
#if defined(__GNUC__)
  __builtin_prefetch(p, 1);
#else
  (void)p;
#endif
}

/// Hands the pages of v's storage past its size back to the system (they read as zeros if
/// touched again): for an array filled to an upper bound and then compacted.
template <class T, class A>
void release_unused(std::vector<T, A>& v) {
#if defined(__linux__)
  constexpr std::uintptr_t kPage = 4096;
  const std::uintptr_t from = (reinterpret_cast<std::uintptr_t>(v.data() + v.size()) + kPage - 1) & ~(kPage - 1);
  const std::uintptr_t to = reinterpret_cast<std::uintptr_t>(v.data() + v.capacity()) & ~(kPage - 1);
  if (to > from) (void)madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED);
#else
  (void)v;
#endif
}

}  // namespace cpsm::detail
