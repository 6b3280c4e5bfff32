#include "mixsup/dds/time.hpp"

#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

namespace mixsup::dds {
namespace {

TEST(DdsTime, SplitsPositiveTimes) {
  builtin_interfaces_msg_dds__Time_ t{};
  from_ns(1'700'000'000'123'456'789, t);
  EXPECT_EQ(t.sec, 1'700'000'000);
  EXPECT_EQ(t.nanosec, 123'456'789U);
  EXPECT_EQ(to_ns(t), 1'700'000'000'123'456'789);
}

TEST(DdsTime, FloorsNegativeTimes) {
  builtin_interfaces_msg_dds__Time_ t{};
  from_ns(-1, t);
  EXPECT_EQ(t.sec, -1);
  EXPECT_EQ(t.nanosec, 999'999'999U);
  EXPECT_EQ(to_ns(t), -1);
  from_ns(-2'000'000'000, t);
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 0U);
  EXPECT_EQ(to_ns(t), -2'000'000'000);
}

TEST(DdsTime, RoundTripsEveryNanosecondOffset) {
  for (std::int64_t ns : {std::int64_t{0}, std::int64_t{999'999'999}, std::int64_t{1'000'000'000},
                          std::int64_t{-999'999'999}, std::int64_t{-1'000'000'001}}) {
    builtin_interfaces_msg_dds__Time_ t{};
    from_ns(ns, t);
    EXPECT_LT(t.nanosec, 1'000'000'000U);
    EXPECT_EQ(to_ns(t), ns) << ns;
  }
}

TEST(DdsTime, SaturatesBeyondInt32Seconds) {
  builtin_interfaces_msg_dds__Time_ t{};
  from_ns(std::numeric_limits<std::int64_t>::max(), t);
  EXPECT_EQ(t.sec, std::numeric_limits<std::int32_t>::max());
  from_ns(std::numeric_limits<std::int64_t>::min(), t);
  EXPECT_EQ(t.sec, std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(t.nanosec, 0U);
}

}  // namespace
}  // namespace mixsup::dds
