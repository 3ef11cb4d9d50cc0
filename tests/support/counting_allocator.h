// A counting global operator new and delete for the allocation tests. Linking
// counting_allocator.cpp (the tangible_counting_allocator object library) replaces them for
// the whole test binary; they count only inside a CountAllocations scope.
#pragma once

#include <cstdint>

namespace tangible::test {

struct AllocationCounts {
  std::uint64_t news = 0;
  std::uint64_t deletes = 0;
};

// Counts the allocations and frees of the calling thread, or of every thread, from
// construction until stop() (or destruction).
class CountAllocations {
 public:
  enum class Scope { kThisThread, kAllThreads };
  explicit CountAllocations(Scope scope = Scope::kThisThread);
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  // Stops counting and returns what was counted; later calls return the same.
  AllocationCounts stop();

 private:
  Scope scope_;
  bool running_ = true;
  AllocationCounts start_, result_;
};

}  // namespace tangible::test
