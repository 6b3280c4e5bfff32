// clean_detections: every drop has its own count, the kept ones are best first, and each
// option can be switched off.

#include "mixsup/detectors/clean.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace mixsup::detectors {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Detection det(float x, float y, std::int32_t cls, float score, float l = 4.0F, float w = 1.8F) {
  return {{x, y, -1.0F, l, w, 1.5F, 0.0F}, cls, score};
}

std::size_t run(std::vector<Detection>& d, const CleanOptions& o, CleanStats& s) {
  const std::size_t n = clean_detections(d, o, s);
  d.resize(n);
  return n;
}

TEST(CleanDetections, DefaultsKeepEveryFiniteDetectionBestFirst) {
  std::vector<Detection> d = {det(0, 0, 1, 0.2F), det(10, 0, 1, 0.9F), det(20, 0, 2, 0.5F)};
  CleanStats s;
  ASSERT_EQ(run(d, {}, s), 3U);
  EXPECT_EQ(d[0].score, 0.9F);
  EXPECT_EQ(d[1].score, 0.5F);
  EXPECT_EQ(d[2].score, 0.2F);
  EXPECT_EQ(s.non_finite + s.below_score + s.duplicates + s.capped, 0U);
}

TEST(CleanDetections, NonFiniteScoreOrBoxFieldIsDroppedAndCounted) {
  constexpr float geometry::Box::*kFields[] = {
      &geometry::Box::x, &geometry::Box::y, &geometry::Box::z,  &geometry::Box::l,
      &geometry::Box::w, &geometry::Box::h, &geometry::Box::yaw};
  std::vector<Detection> d;
  for (int field = 0; field < 8; ++field) {
    Detection x = det(static_cast<float>(field) * 10.0F, 0, 1, 0.8F);
    float& f = field == 7 ? x.score : x.box.*kFields[field];
    f = field % 2 == 0 ? kNaN : -kInf;
    d.push_back(x);
  }
  d.push_back(det(100, 0, 1, 0.7F));
  CleanStats s;
  ASSERT_EQ(run(d, {}, s), 1U);
  EXPECT_EQ(s.non_finite, 8U);
  EXPECT_EQ(d[0].box.x, 100.0F);
}

TEST(CleanDetections, BelowMinScoreIsDroppedAndCounted) {
  std::vector<Detection> d = {det(0, 0, 1, 0.29F), det(10, 0, 1, 0.3F), det(20, 0, 1, 0.1F),
                              det(30, 0, 1, 0.95F)};
  CleanStats s;
  ASSERT_EQ(run(d, {.min_score = 0.3F}, s), 2U);
  EXPECT_EQ(s.below_score, 2U);
  EXPECT_EQ(d[0].score, 0.95F);
  EXPECT_EQ(d[1].score, 0.3F);  // the threshold itself is kept
}

TEST(CleanDetections, SameCentreOtherClassKeepsTheHigherScore) {
  // What the issue saw: a car and a "pedestrian" decoded at the same pixel.
  std::vector<Detection> d = {det(5, 5, 7, 0.6F, 0.8F, 0.6F), det(5, 5, 1, 0.8F),
                              det(30, 0, 2, 0.5F)};
  CleanStats s;
  ASSERT_EQ(run(d, {.duplicate_distance = 0.5F}, s), 2U);
  EXPECT_EQ(s.duplicates, 1U);
  EXPECT_EQ(d[0].cls, 1);
  EXPECT_EQ(d[0].score, 0.8F);
  EXPECT_EQ(d[1].cls, 2);
}

TEST(CleanDetections, SameClassNeighboursAreNotDuplicates) {
  // Two pedestrians 0.3 m apart: the decoder's per-class NMS owns same-class overlaps.
  std::vector<Detection> d = {det(5, 5, 7, 0.6F, 0.8F, 0.6F), det(5.3F, 5, 7, 0.7F, 0.8F, 0.6F)};
  CleanStats s;
  ASSERT_EQ(run(d, {.duplicate_distance = 0.5F, .duplicate_iou = 0.1F}, s), 2U);
  EXPECT_EQ(s.duplicates, 0U);
}

TEST(CleanDetections, OverlapByIouCountsAsTheSamePlace) {
  // Centres 1 m apart (beyond the distance test), BEV IoU of two 4 x 1.8 m boxes 0.6.
  std::vector<Detection> d = {det(0, 0, 1, 0.9F), det(1.0F, 0, 2, 0.8F), det(3.5F, 0, 3, 0.7F)};
  CleanStats s;
  ASSERT_EQ(run(d, {.duplicate_distance = 0.5F, .duplicate_iou = 0.5F}, s), 2U);
  EXPECT_EQ(s.duplicates, 1U);
  EXPECT_EQ(d[1].cls, 3);  // BEV IoU with the car 0.9 / 13.5: kept
  // IoU test off: all three stay.
  d = {det(0, 0, 1, 0.9F), det(1.0F, 0, 2, 0.8F), det(3.5F, 0, 3, 0.7F)};
  ASSERT_EQ(run(d, {.duplicate_distance = 0.5F}, s), 3U);
  EXPECT_EQ(s.duplicates, 0U);
}

TEST(CleanDetections, ASuppressedDetectionSuppressesNothing) {
  // b duplicates a; c duplicates b but not a: c stays (greedy against kept ones only).
  std::vector<Detection> d = {det(0, 0, 1, 0.9F), det(0.4F, 0, 2, 0.8F), det(0.8F, 0, 1, 0.7F)};
  CleanStats s;
  ASSERT_EQ(run(d, {.duplicate_distance = 0.5F}, s), 2U);
  EXPECT_EQ(s.duplicates, 1U);
  EXPECT_EQ(d[1].box.x, 0.8F);
}

TEST(CleanDetections, CapKeepsTheBestAndCountsTheRest) {
  std::vector<Detection> d;
  for (int i = 0; i < 10; ++i) {
    d.push_back(det(10.0F * static_cast<float>(i), 0, 1, 0.05F * static_cast<float>(i + 1)));
  }
  CleanStats s;
  ASSERT_EQ(run(d, {.max_objects = 4}, s), 4U);
  EXPECT_EQ(s.capped, 6U);
  EXPECT_EQ(d[0].score, 0.5F);
  EXPECT_EQ(d[3].score, 0.35F);
  // At the cap exactly: nothing counted.
  d.assign(4, det(0, 0, 1, 0.5F));
  for (std::size_t i = 0; i < 4; ++i) {
    d[i].box.x = 10.0F * static_cast<float>(i);
  }
  ASSERT_EQ(run(d, {.max_objects = 4}, s), 4U);
  EXPECT_EQ(s.capped, 0U);
}

TEST(CleanDetections, EqualScoresKeepTheirOrder) {
  std::vector<Detection> d = {det(0, 0, 1, 0.5F), det(10, 0, 1, 0.5F), det(20, 0, 1, 0.6F)};
  CleanStats s;
  ASSERT_EQ(run(d, {}, s), 3U);
  EXPECT_EQ(d[0].box.x, 20.0F);
  EXPECT_EQ(d[1].box.x, 0.0F);
  EXPECT_EQ(d[2].box.x, 10.0F);
}

TEST(CleanDetections, EmptyInputIsFine) {
  std::vector<Detection> d;
  CleanStats s;
  EXPECT_EQ(run(d, {.min_score = 0.3F, .duplicate_distance = 1.0F, .max_objects = 1}, s), 0U);
}

TEST(CleanDetections, CheckRefusesUnusableOptions) {
  EXPECT_EQ(check(CleanOptions{}), nullptr);
  EXPECT_EQ(check({.min_score = 0.3F, .duplicate_distance = 0.5F, .duplicate_iou = 0.5F}), nullptr);
  EXPECT_NE(check({.min_score = -0.1F}), nullptr);
  EXPECT_NE(check({.min_score = kNaN}), nullptr);
  EXPECT_NE(check({.duplicate_distance = -1.0F}), nullptr);
  EXPECT_NE(check({.duplicate_distance = kInf}), nullptr);
  EXPECT_NE(check({.duplicate_iou = kNaN}), nullptr);
  EXPECT_NE(check({.duplicate_iou = -0.5F}), nullptr);
}

}  // namespace
}  // namespace mixsup::detectors
