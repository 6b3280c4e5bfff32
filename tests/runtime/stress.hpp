#pragma once
// Helpers for the two-thread stress tests.

#include <cstdint>
#include <thread>

#include "mixsup/testing/threads.hpp"  // MIXSUP_REQUIRE_THREADS

namespace mixsup::runtime::testing {

// Spinning politely: the test machines are small and shared, and a spinning thread must not
// starve the one it waits for.
inline void backoff(std::uint32_t& spins) {
  if (++spins > 64) {
    std::this_thread::yield();
    spins = 0;
  }
}

}  // namespace mixsup::runtime::testing
