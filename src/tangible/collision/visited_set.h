// A set of primitives seen during one tracker call, with O(1) insert: the tracker's loops stop
// when a primitive comes back, and a scan of everything seen so far would make a long walk (a
// fast slide, a crawl of Algorithm 1 up to its bound) quadratic. Open addressing over a table
// sized once; a new generation empties it without touching memory. Allocation-free after
// construction; not thread-safe.
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "tangible/core/types.h"

namespace tangible {

class VisitedSet {
 public:
  // Room for `capacity` inserts per generation at a load factor of at most 1/2.
  explicit VisitedSet(std::size_t capacity) : slots_(std::bit_ceil(2 * capacity + 2)) {}

  // Empties the set.
  void clear() noexcept {
    if (++generation_ == 0) {  // after 2^32 generations: wipe once, then go on
      for (Slot& s : slots_) s = {};
      generation_ = 1;
    }
  }

  // Adds p; false when p was already in the set.
  bool insert(PrimitiveRef p) noexcept {
    const std::uint64_t key = (static_cast<std::uint64_t>(p.kind) << 32) | p.id;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(key) & mask;; i = (i + 1) & mask) {
      Slot& s = slots_[i];
      if (s.generation != generation_) {
        s = {key, generation_};
        return true;
      }
      if (s.key == key) return false;
    }
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t generation = 0;  // 0 never matches: generations start at 1
  };
  static std::uint64_t hash(std::uint64_t x) noexcept {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    return x ^ (x >> 33);
  }
  std::vector<Slot> slots_;
  std::uint32_t generation_ = 0;
};

}  // namespace tangible
