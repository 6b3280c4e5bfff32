#pragma once
// Counts heap calls of the current thread by interposing malloc, calloc, realloc, free, the
// aligned allocators and every operator new / delete in the test binary that links this
// library. glibc has no malloc hooks, so interposition is how "allocates nothing" is proven.
//
// Under AddressSanitizer or ThreadSanitizer the sanitizer owns the allocator, so nothing is
// interposed and counting_available() is false: tests skip rather than pass vacuously.

#include <cstdint>

namespace mixsup::testing {

struct HeapCounts {
  std::uint64_t allocations = 0;  // malloc, calloc, realloc, aligned forms, operator new
  std::uint64_t frees = 0;        // free, operator delete
  [[nodiscard]] std::uint64_t total() const noexcept { return allocations + frees; }
};

[[nodiscard]] bool counting_available() noexcept;

// Counts the calls this thread makes while the scope is alive. Scopes do not nest.
class CountHeapCalls {
 public:
  CountHeapCalls() noexcept;
  ~CountHeapCalls();
  CountHeapCalls(const CountHeapCalls&) = delete;
  CountHeapCalls& operator=(const CountHeapCalls&) = delete;
  [[nodiscard]] HeapCounts counts() const noexcept;
};

// Keeps the compiler from eliding an allocation paired with its release (C++14 allows it),
// so positive controls really reach the allocator.
template <typename T>
inline void escape(T* p) noexcept {
  asm volatile("" : : "g"(p) : "memory");
}

}  // namespace mixsup::testing
