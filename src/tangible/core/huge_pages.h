// Large arrays backed by transparent huge pages. Faulting in fresh 4 KiB pages dominated
// reading and preprocessing multi-million-triangle meshes (the kernel zeroes and maps each
// one); with THP in "madvise" mode (Debian's default) 2 MiB pages make that almost free.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tangible {

// Asks for huge pages on the whole 2 MiB pages inside [data, data + bytes). Advice only:
// failure (or a kernel without THP) is harmless.
inline void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// Gives v fresh capacity for n elements, with huge pages advised before the first touch, when
// it has less; returns whether it did (the new pages are then not yet faulted in).
template <typename T>
bool reserve_with_huge_pages(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return false;
  std::vector<T>().swap(v);
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  return true;
}

// v.resize(n) / v.assign(n, value) for a fresh vector, advising huge pages before the first touch.
template <typename T>
void resize_with_huge_pages(std::vector<T>& v, std::size_t n) {
  reserve_with_huge_pages(v, n);
  v.resize(n);
}
template <typename T>
void assign_with_huge_pages(std::vector<T>& v, std::size_t n, const T& value) {
  reserve_with_huge_pages(v, n);
  v.assign(n, value);
}

}  // namespace tangible
