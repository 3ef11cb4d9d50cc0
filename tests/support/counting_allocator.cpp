#include "counting_allocator.h"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<int> g_all_threads{0};
thread_local int t_this_thread = 0;
std::atomic<std::uint64_t> g_news{0}, g_deletes{0};

bool counting() { return t_this_thread > 0 || g_all_threads.load(std::memory_order_relaxed) > 0; }

tangible::test::AllocationCounts snapshot() { return {g_news.load(), g_deletes.load()}; }

// Out of line, so GCC does not pair the inlined operators with malloc and free in its warnings.
[[gnu::noinline]] void* counted_new(std::size_t size, std::size_t align = 0) {
  if (counting()) g_news.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (size + align - 1) / align * align)
                                              : std::malloc(size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
[[gnu::noinline]] void* counted_new_nothrow(std::size_t size) noexcept {
  try {
    return counted_new(size);
  } catch (...) {
    return nullptr;
  }
}
[[gnu::noinline]] void counted_delete(void* p) noexcept {
  if (p != nullptr && counting()) g_deletes.fetch_add(1, std::memory_order_relaxed);
  std::free(p);
}
}  // namespace

namespace tangible::test {

CountAllocations::CountAllocations(Scope scope) : scope_(scope) {
  start_ = snapshot();
  if (scope_ == Scope::kThisThread)
    ++t_this_thread;
  else
    g_all_threads.fetch_add(1);
}

CountAllocations::~CountAllocations() { stop(); }

AllocationCounts CountAllocations::stop() {
  if (!running_) return result_;
  running_ = false;
  if (scope_ == Scope::kThisThread)
    --t_this_thread;
  else
    g_all_threads.fetch_sub(1);
  const AllocationCounts now = snapshot();
  result_ = {now.news - start_.news, now.deletes - start_.deletes};
  return result_;
}

}  // namespace tangible::test

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new_nothrow(n); }
void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { counted_delete(p); }
