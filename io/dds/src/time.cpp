#include "mixsup/dds/time.hpp"

#include <limits>

namespace mixsup::dds {
namespace {
constexpr std::int64_t kNsPerSec = 1'000'000'000;
}

std::int64_t to_ns(const builtin_interfaces_msg_dds__Time_& time) noexcept {
  return std::int64_t{time.sec} * kNsPerSec + std::int64_t{time.nanosec};
}

void from_ns(std::int64_t ns, builtin_interfaces_msg_dds__Time_& time) noexcept {
  std::int64_t sec = ns / kNsPerSec;
  std::int64_t rem = ns % kNsPerSec;
  if (rem < 0) {  // C++ division truncates toward zero; the wire wants the floor
    sec -= 1;
    rem += kNsPerSec;
  }
  constexpr std::int64_t lo = std::numeric_limits<std::int32_t>::min();
  constexpr std::int64_t hi = std::numeric_limits<std::int32_t>::max();
  if (sec < lo) {
    time.sec = std::numeric_limits<std::int32_t>::min();
    time.nanosec = 0;
    return;
  }
  if (sec > hi) {
    time.sec = std::numeric_limits<std::int32_t>::max();
    time.nanosec = static_cast<std::uint32_t>(kNsPerSec - 1);
    return;
  }
  time.sec = static_cast<std::int32_t>(sec);
  time.nanosec = static_cast<std::uint32_t>(rem);
}

}  // namespace mixsup::dds
