// Counts heap allocations made through the global operator new, to check that step() allocates
// nothing. Include in exactly ONE translation unit of a test executable: it replaces the global
// allocation functions (they cannot be inline).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace onsac::optim::test {
inline std::atomic<long> g_allocations{0};
// Out of line so that the compiler does not pair the malloc() in operator new with the free() in
// operator delete across the replacement (-Wmismatched-new-delete).
[[gnu::noinline]] inline void* acquire(std::size_t n) { return std::malloc(n == 0 ? 1 : n); }
[[gnu::noinline]] inline void release(void* p) noexcept { std::free(p); }
}  // namespace onsac::optim::test

void* operator new(std::size_t n) {
  onsac::optim::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = onsac::optim::test::acquire(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { onsac::optim::test::release(p); }
void operator delete[](void* p) noexcept { onsac::optim::test::release(p); }
void operator delete(void* p, std::size_t) noexcept { onsac::optim::test::release(p); }
void operator delete[](void* p, std::size_t) noexcept { onsac::optim::test::release(p); }
