#include "mixsup/eval/panoptic.hpp"

#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace mixsup::eval {
namespace {

std::vector<std::uint32_t> range(std::uint32_t lo, std::uint32_t hi) {
  std::vector<std::uint32_t> v(hi - lo);
  std::iota(v.begin(), v.end(), lo);
  return v;
}

TEST(PanopticTest, HandCase) {
  const std::vector<std::uint8_t> all(200, 1);
  const std::vector<PanopticSegment> truth{
      {io::ObjectClass::car, range(0, 40)},           // matched (IoU 30/40)
      {io::ObjectClass::car, range(40, 80)},          // half covered: FN
      {io::ObjectClass::pedestrian, range(80, 100)},  // class confused: FN
      {io::ObjectClass::cyclist, range(100, 110)},    // 10 points, missed: neither FP nor FN
  };
  const std::vector<PanopticSegment> pred{
      {io::ObjectClass::car, range(0, 30)},
      {io::ObjectClass::car, range(40, 60)},           // IoU 0.5 exactly: no match, FP
      {io::ObjectClass::cyclist, range(80, 100)},      // wrong class: FP
      {io::ObjectClass::pedestrian, range(150, 160)},  // 10 points on nothing: ignored
  };
  PanopticReport r;
  add_frame(r, pred, truth, all);
  const PanopticCounts& car = r.classes[0];
  EXPECT_EQ(car.tp, 1U);
  EXPECT_EQ(car.fp, 1U);
  EXPECT_EQ(car.fn, 1U);
  EXPECT_DOUBLE_EQ(car.sq(), 0.75);
  EXPECT_DOUBLE_EQ(car.rq(), 0.5);
  EXPECT_DOUBLE_EQ(car.pq(), 0.375);
  EXPECT_EQ(r.classes[1].fn, 1U);
  EXPECT_EQ(r.classes[1].fp, 0U);
  EXPECT_EQ(r.classes[2].fp, 1U);
  EXPECT_EQ(r.classes[2].fn, 0U);
  EXPECT_DOUBLE_EQ(r.pq(), 0.375 / 3.0);
}

TEST(PanopticTest, FifteenPointRuleCountsScoredPointsOnly) {
  const std::vector<PanopticSegment> truth{{io::ObjectClass::car, range(0, 20)}};
  std::vector<std::uint8_t> scored(20, 1);
  PanopticReport a;
  add_frame(a, {}, truth, scored);
  EXPECT_EQ(a.classes[0].fn, 1U);                   // 20 points missed
  std::fill(scored.begin() + 14, scored.end(), 0);  // 14 points in view
  PanopticReport b;
  add_frame(b, {}, truth, scored);
  EXPECT_TRUE(b.classes[0].empty());
  // A small segment still counts when it matches.
  PanopticReport c;
  const std::vector<PanopticSegment> pred{{io::ObjectClass::car, range(0, 10)}};
  add_frame(c, pred, truth, scored);
  EXPECT_EQ(c.classes[0].tp, 1U);
  EXPECT_DOUBLE_EQ(c.classes[0].sq(), 10.0 / 14.0);
}

TEST(PanopticTest, PerfectSegmentsScoreOne) {
  const std::vector<PanopticSegment> truth{{io::ObjectClass::car, range(0, 20)},
                                           {io::ObjectClass::pedestrian, range(20, 50)}};
  PanopticReport r;
  add_frame(r, truth, truth, std::vector<std::uint8_t>(50, 1));
  EXPECT_DOUBLE_EQ(r.pq(), 1.0);
  EXPECT_DOUBLE_EQ(r.rq(), 1.0);
  EXPECT_THROW(add_frame(r, truth, truth, std::vector<std::uint8_t>(30, 1)), std::out_of_range);
}

}  // namespace
}  // namespace mixsup::eval
