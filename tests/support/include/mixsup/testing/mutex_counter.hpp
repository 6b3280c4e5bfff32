#pragma once
// Counts the current thread's pthread_mutex_lock / trylock / timedlock calls by interposing
// them in the test binary that links this library (the real functions are found with
// dlsym(RTLD_NEXT)). std::mutex, std::condition_variable waits, stdio locking and most of
// libstdc++'s locks go through these, so a zero proves a loop takes no mutex.
//
// Under ThreadSanitizer the sanitizer interposes pthread itself, so nothing is interposed and
// counting_available() is false: tests skip rather than pass vacuously.

#include <cstdint>

namespace mixsup::testing {

[[nodiscard]] bool mutex_counting_available() noexcept;

// Counts the calls this thread makes while the scope is alive. Scopes do not nest.
class CountMutexLocks {
 public:
  CountMutexLocks() noexcept;
  ~CountMutexLocks();
  CountMutexLocks(const CountMutexLocks&) = delete;
  CountMutexLocks& operator=(const CountMutexLocks&) = delete;
  [[nodiscard]] std::uint64_t locks() const noexcept;  // lock, trylock and timedlock calls
};

}  // namespace mixsup::testing
