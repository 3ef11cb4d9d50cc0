// Parallel building blocks of the preprocessing steps (clean, topology) whose results do not
// depend on the number of threads: ordered compaction, first-of-equal-keys search.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "tangible/core/huge_pages.h"
#include "tangible/core/types.h"

namespace tangible {

// Calls body(begin, end) on consecutive index ranges of [0, n), in parallel.
template <typename Body>
void parallel_blocks(std::uint32_t n, std::uint32_t grain, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::uint32_t>& r) { body(r.begin(), r.end()); });
}

// Writes one byte in every 4 KiB page of freshly allocated [data, data + bytes), in parallel.
// The first touch of fresh memory is what costs (the kernel zeroes each page; in a virtual
// machine the host backs it too), so it is spread over the threads before the serial
// zero-fill of std::vector runs on resident pages (docs/experiments/2026-12-prep-on-two-cores.md).
inline void prefault_pages(void* data, std::size_t bytes) {
  constexpr std::size_t kPage = 4096;
  auto* p = static_cast<unsigned char*>(data);
  const std::size_t pages = (bytes + kPage - 1) / kPage;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pages, 512), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) p[i * kPage] = 0;
  });
}

// resize_with_huge_pages / assign_with_huge_pages (core/huge_pages.h) that fault the fresh
// pages in from all threads first.
template <typename T>
void resize_prefaulted(std::vector<T>& v, std::size_t n) {
  if (reserve_with_huge_pages(v, n)) prefault_pages(v.data(), n * sizeof(T));
  v.resize(n);
}
template <typename T>
void assign_prefaulted(std::vector<T>& v, std::size_t n, const T& value) {
  resize_prefaulted(v, n);
  std::fill(v.begin(), v.end(), value);
}

// The indices i in [0, n) with keep(i), in increasing order (a parallel copy_if: count per
// fixed block, prefix sum, fill).
template <typename Keep>
std::vector<std::uint32_t> parallel_compact(std::uint32_t n, Keep&& keep) {
  constexpr std::uint32_t kBlock = 1u << 16;
  const std::uint32_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::uint32_t> offsets(std::size_t{blocks} + 1, 0);
  parallel_blocks(blocks, 1, [&](std::uint32_t b0, std::uint32_t b1) {
    for (std::uint32_t b = b0; b < b1; ++b) {
      std::uint32_t count = 0;
      for (std::uint32_t i = b * kBlock, end = std::min(n, (b + 1) * kBlock); i < end; ++i) count += keep(i) ? 1 : 0;
      offsets[b + 1] = count;
    }
  });
  for (std::uint32_t b = 0; b < blocks; ++b) offsets[b + 1] += offsets[b];
  std::vector<std::uint32_t> out;
  resize_prefaulted(out, offsets[blocks]);
  parallel_blocks(blocks, 1, [&](std::uint32_t b0, std::uint32_t b1) {
    for (std::uint32_t b = b0; b < b1; ++b) {
      std::uint32_t at = offsets[b];
      for (std::uint32_t i = b * kBlock, end = std::min(n, (b + 1) * kBlock); i < end; ++i)
        if (keep(i)) out[at++] = i;
    }
  });
  return out;
}

// Among the items i in [0, n) with include(i), finds those equal to a smaller item and calls
// on_repeat(i, first) with `first` the smallest item equal to i (each i at most once, from any
// thread). hash(i) is a 64-bit hash, equal(i, j) an equivalence that implies equal hashes.
// Radix-partitioned hashing: items are scattered by the hash's top bits into partitions small
// enough for a cache-resident table each, keeping index order inside each partition, so the
// partitions are independent and the first item of each key is found in a single scan.
template <typename Include, typename Hash, typename Equal, typename OnRepeat>
void for_each_repeat(std::uint32_t n, Include&& include, Hash&& hash, Equal&& equal, OnRepeat&& on_repeat) {
  if (n == 0) return;
  constexpr std::uint32_t kChunk = 1u << 17;
  const std::uint32_t chunks = (n + kChunk - 1) / kChunk;
  int bits = 0;
  while (bits < 12 && (std::size_t{n} >> bits) > 4096) ++bits;
  const std::uint32_t parts = 1u << bits;
  auto part_of = [bits](std::uint64_t h) {
    return bits == 0 ? std::uint32_t{0} : static_cast<std::uint32_t>(h >> (64 - bits));
  };

  // counts[c * parts + p]: items of chunk c in partition p; then their first slot in `entries`.
  std::vector<std::uint32_t> counts(std::size_t{chunks} * parts, 0);
  parallel_blocks(chunks, 1, [&](std::uint32_t c0, std::uint32_t c1) {
    for (std::uint32_t c = c0; c < c1; ++c) {
      std::uint32_t* count = &counts[std::size_t{c} * parts];
      for (std::uint32_t i = c * kChunk, end = std::min(n, (c + 1) * kChunk); i < end; ++i)
        if (include(i)) ++count[part_of(hash(i))];
    }
  });
  std::vector<std::uint32_t> part_begin(std::size_t{parts} + 1, 0);
  {
    std::uint32_t total = 0;
    for (std::uint32_t p = 0; p < parts; ++p) {
      part_begin[p] = total;
      for (std::uint32_t c = 0; c < chunks; ++c) {
        const std::uint32_t count = counts[std::size_t{c} * parts + p];
        counts[std::size_t{c} * parts + p] = total;
        total += count;
      }
    }
    part_begin[parts] = total;
  }
  // Entry: the hash's low 32 bits above the item index.
  std::vector<std::uint64_t> entries;
  resize_prefaulted(entries, part_begin[parts]);
  parallel_blocks(chunks, 1, [&](std::uint32_t c0, std::uint32_t c1) {
    for (std::uint32_t c = c0; c < c1; ++c) {
      std::uint32_t* cursor = &counts[std::size_t{c} * parts];
      for (std::uint32_t i = c * kChunk, end = std::min(n, (c + 1) * kChunk); i < end; ++i)
        if (include(i)) {
          const std::uint64_t h = hash(i);
          entries[cursor[part_of(h)]++] = h << 32 | i;
        }
    }
  });

  parallel_blocks(parts, 1, [&](std::uint32_t p0, std::uint32_t p1) {
    std::vector<std::uint32_t> table;
    for (std::uint32_t p = p0; p < p1; ++p) {
      const std::uint32_t begin = part_begin[p], size = part_begin[p + 1] - begin;
      const std::size_t mask = std::bit_ceil(std::max<std::size_t>(16, 2 * std::size_t{size})) - 1;
      table.assign(mask + 1, kInvalidId);
      for (std::uint32_t k = 0; k < size; ++k) {
        const std::uint64_t entry = entries[begin + k];
        const auto h = static_cast<std::uint32_t>(entry >> 32);
        const auto item = static_cast<std::uint32_t>(entry);
        std::size_t slot = (h ^ (h >> 15)) & mask;
        while (true) {
          const std::uint32_t other = table[slot];
          if (other == kInvalidId) {
            table[slot] = k;
            break;
          }
          const std::uint64_t other_entry = entries[begin + other];
          if (static_cast<std::uint32_t>(other_entry >> 32) == h &&
              equal(static_cast<std::uint32_t>(other_entry), item)) {
            on_repeat(item, static_cast<std::uint32_t>(other_entry));
            break;
          }
          slot = (slot + 1) & mask;
        }
      }
    }
  });
}

}  // namespace tangible
