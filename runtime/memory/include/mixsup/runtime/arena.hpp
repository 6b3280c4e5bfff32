#pragma once
// The runtime's memory: one allocation at start-up, laid out by a MemoryPlan, touched page by
// page (and optionally mlock()ed) so the hot path never page-faults into fresh memory. Regions
// are handed out as typed spans with bounds and alignment checks that return status values.
// Nothing is ever reallocated: asking for more than the plan gave is an error value.

#include <cstddef>
#include <memory>
#include <new>
#include <span>
#include <string_view>
#include <type_traits>

#include "mixsup/runtime/memory_plan.hpp"
#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

struct ArenaOptions {
  // mlock() the arena so it is never paged out. Failure (RLIMIT_MEMLOCK is often 8 MiB) is
  // reported by Arena::lock_error(), not fatal: the arena works, it just may be swapped.
  bool lock_memory = false;
};

class Arena {
 public:
  Arena() = default;
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  Arena(Arena&& other) noexcept;
  Arena& operator=(Arena&& other) noexcept;

  // Allocates plan.total_bytes() once, zero-filled. A second call returns already_allocated.
  // The arena keeps a copy of the plan, so the plan may go out of scope.
  [[nodiscard]] Status allocate(const MemoryPlan& plan, const ArenaOptions& options = {});

  [[nodiscard]] bool allocated() const noexcept { return base_ != nullptr; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::byte* data() const noexcept { return base_; }
  [[nodiscard]] const MemoryPlan& plan() const noexcept { return plan_; }
  [[nodiscard]] bool locked() const noexcept { return locked_; }
  // errno of a failed mlock(), 0 when it succeeded or was not asked for.
  [[nodiscard]] int lock_error() const noexcept { return lock_error_; }

  // The bytes of a region.
  [[nodiscard]] Status bytes(std::string_view name, std::span<std::byte>& out) const noexcept;

  // Elements [first, first + count) of a region viewed as T; count == whole means "to the end".
  // T must be an implicit-lifetime type (trivially copyable and destructible): the zeroed
  // arena memory then holds Ts without a constructor running.
  static constexpr std::size_t whole = static_cast<std::size_t>(-1);
  template <typename T>
  [[nodiscard]] Status view(std::string_view name, std::span<T>& out, std::size_t first = 0,
                            std::size_t count = whole) const noexcept {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                  "arena views hold implicit-lifetime types; use construct() for others");
    std::span<std::byte> raw;
    const Status s = typed_bytes(name, alignof(T), sizeof(T), first, count, raw);
    if (s != Status::ok) {
      return s;
    }
    out = std::span<T>(std::launder(reinterpret_cast<T*>(raw.data())), raw.size() / sizeof(T));
    return Status::ok;
  }

  // Like view(), but value-constructs each element in place (for std::atomic and other types
  // that need a constructor). Start-up only. T must be trivially destructible: the arena
  // never runs destructors.
  template <typename T>
  [[nodiscard]] Status construct(std::string_view name, std::span<T>& out, std::size_t first = 0,
                                 std::size_t count = whole) noexcept {
    static_assert(std::is_trivially_destructible_v<T>, "the arena never runs destructors");
    static_assert(std::is_nothrow_default_constructible_v<T>);
    std::span<std::byte> raw;
    const Status s = typed_bytes(name, alignof(T), sizeof(T), first, count, raw);
    if (s != Status::ok) {
      return s;
    }
    T* p = nullptr;
    for (std::size_t i = 0; i < raw.size() / sizeof(T); ++i) {
      T* e = ::new (static_cast<void*>(raw.data() + i * sizeof(T))) T();
      if (i == 0) {
        p = e;
      }
    }
    out = std::span<T>(p, raw.size() / sizeof(T));
    return Status::ok;
  }

 private:
  [[nodiscard]] Status typed_bytes(std::string_view name, std::size_t alignment,
                                   std::size_t element_size, std::size_t first, std::size_t count,
                                   std::span<std::byte>& out) const noexcept;
  void release() noexcept;

  MemoryPlan plan_;
  std::byte* base_ = nullptr;
  std::size_t size_ = 0;
  bool locked_ = false;
  int lock_error_ = 0;
};

}  // namespace mixsup::runtime
