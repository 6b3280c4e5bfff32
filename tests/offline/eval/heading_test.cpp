// The heading's sign: AOS beside AP in the synthetic protocol, and the flip rate of matched
// objects. A box turned by 180 degrees scores the same AP and no AOS.

#include "mixsup/eval/heading.hpp"

#include <numbers>

#include <gtest/gtest.h>

#include "scenes.hpp"

namespace mixsup::eval {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

std::vector<FrameObjects> frames_of(const testing::Scene& s) {
  std::vector<FrameObjects> f;
  for (std::size_t i = 0; i < s.gt.size(); ++i) {
    f.push_back({s.gt[i], s.det[i]});
  }
  return f;
}

EvalResult run_heading(const testing::Scene& s) {
  return evaluate(std::span<const std::vector<io::Object>>(s.gt),
                  std::span<const std::vector<io::Object>>(s.det), EvalConfig::synthetic());
}

TEST(YawError, WrapsToHalfATurn) {
  EXPECT_NEAR(yaw_error(0.1, -0.1), 0.2, 1e-12);
  EXPECT_NEAR(yaw_error(3.1, -3.1), 2 * std::numbers::pi - 6.2, 1e-12);
  EXPECT_NEAR(yaw_error(0.0, std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(yaw_error(10.0, 10.0 - 4 * std::numbers::pi), 0.0, 1e-9);
}

TEST(Aos, EqualsApWhenEveryHeadingIsRight) {
  const Curve c = run_heading(testing::grid(io::ObjectType::car, 45))
                      .of(io::ObjectClass::car)
                      .curve(Metric::bev, io::Difficulty::moderate);
  EXPECT_NEAR(c.ap_r40, 100.0, 1e-9);
  EXPECT_NEAR(c.aos_r40, 100.0, 1e-9);
}

TEST(Aos, IsZeroForBoxesTurnedBackwardsWhileApDoesNotMove) {
  testing::Scene s = testing::grid(io::ObjectType::car, 45);
  for (auto& frame : s.det) {
    for (io::Object& d : frame) {
      d.box.yaw += kPi;
    }
  }
  const Curve c =
      run_heading(s).of(io::ObjectClass::car).curve(Metric::bev, io::Difficulty::moderate);
  EXPECT_NEAR(c.ap_r40, 100.0, 1e-9);
  EXPECT_NEAR(c.aos_r40, 0.0, 1e-6);
  // A 90-degree error of a square-footprint object is half similar.
  testing::Scene q = testing::grid(io::ObjectType::pedestrian, 45);
  for (auto& frame : q.det) {
    for (io::Object& d : frame) {
      d.box.w = d.box.l;
      d.box.yaw += kPi / 2;
    }
  }
  for (auto& frame : q.gt) {
    for (io::Object& g : frame) {
      g.box.w = g.box.l;
    }
  }
  const Curve p =
      run_heading(q).of(io::ObjectClass::pedestrian).curve(Metric::bev, io::Difficulty::easy);
  EXPECT_NEAR(p.aos_r40, 0.5 * p.ap_r40, 1e-4);
}

TEST(HeadingFlips, CountsMatchedObjectsTurnedMoreThanAQuarter) {
  testing::Scene s = testing::grid(io::ObjectType::car, 40);
  std::size_t k = 0;
  for (std::size_t f = 0; f < s.det.size(); ++f) {
    for (std::size_t i = 0; i < s.det[f].size(); ++i, ++k) {
      s.gt[f][i].num_points = k % 2 == 0 ? 50 : 5;
      if (k % 4 == 0) {
        s.det[f][i].box.yaw += kPi;  // flipped, and dense
      } else if (k % 4 == 1) {
        s.det[f][i].box.yaw -= 0.05F * kPi;  // 9 degrees off: matched, not flipped
      }
    }
  }
  s.det[0].push_back(testing::object(io::ObjectType::car, 500.0F, 500.0F));  // matches nothing
  const auto h = heading_flips(frames_of(s), EvalConfig::synthetic());
  const HeadingStats& car = h[static_cast<std::size_t>(io::ObjectClass::car)];
  EXPECT_EQ(car.matched, 40U);
  EXPECT_EQ(car.flipped, 10U);
  EXPECT_EQ(car.matched_dense, 20U);
  EXPECT_EQ(car.flipped_dense, 10U);
  EXPECT_DOUBLE_EQ(car.rate(), 0.25);
  EXPECT_DOUBLE_EQ(car.dense_rate(), 0.5);
  EXPECT_EQ(h[static_cast<std::size_t>(io::ObjectClass::cyclist)].matched, 0U);
  EXPECT_EQ(h[static_cast<std::size_t>(io::ObjectClass::cyclist)].rate(), 0.0);
}

TEST(HeadingFlips, AScoreFloorLeavesLowDetectionsOut) {
  const testing::Scene s = testing::grid(io::ObjectType::car, 40);  // scores 0.9 .. 0.12
  const auto all = heading_flips(frames_of(s), EvalConfig::synthetic(), 0.0);
  const auto high = heading_flips(frames_of(s), EvalConfig::synthetic(), 0.5);
  EXPECT_EQ(all[0].matched, 40U);
  EXPECT_EQ(high[0].matched, 20U);
}

}  // namespace
}  // namespace mixsup::eval
