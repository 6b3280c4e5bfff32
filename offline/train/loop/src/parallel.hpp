#pragma once
// Runs fn(i) for every i in [0, count), item i on thread i % threads (thread 0 is the caller's),
// then rethrows the first exception a thread caught. Which thread does an item never changes
// its result: every item has its own seed and its own output slot.

#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace mixsup::train::detail {

template <typename Fn>
void for_each_strided(std::size_t count, int threads, const Fn& fn) {
  const auto stride = static_cast<std::size_t>(threads < 1 ? 1 : threads);
  std::vector<std::exception_ptr> errors(stride);
  const auto work = [&](std::size_t t) {
    try {
      for (std::size_t i = t; i < count; i += stride) {
        fn(i, t);
      }
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < stride; ++t) {
    pool.emplace_back(work, t);
  }
  work(0);
  for (std::thread& th : pool) {
    th.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
}

}  // namespace mixsup::train::detail
