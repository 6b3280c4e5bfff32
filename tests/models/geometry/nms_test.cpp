#include "mixsup/geometry/nms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"

#include "random_boxes.hpp"

namespace mixsup::geometry {
namespace {

using testing::random_box;
using testing::Rng;

struct Buffers {
  explicit Buffers(std::size_t n) : order(n), footprints(n), keep(n) {}
  NmsScratch scratch() { return {order, footprints}; }
  std::vector<std::int32_t> order;
  std::vector<BevFootprint> footprints;
  std::vector<std::int32_t> keep;
};

std::vector<std::int32_t> run_bev(std::span<const Box> boxes, std::span<const float> scores,
                                  float threshold, NmsLimits limits) {
  Buffers buf(boxes.size());
  const NmsResult r = nms_bev(boxes, scores, threshold, limits, buf.scratch(), buf.keep);
  EXPECT_EQ(r.status, Status::ok);
  return {buf.keep.begin(), buf.keep.begin() + static_cast<std::ptrdiff_t>(r.kept)};
}

std::vector<std::int32_t> run_circle(std::span<const Box> boxes, std::span<const float> scores,
                                     float radius, NmsLimits limits) {
  Buffers buf(boxes.size());
  const NmsResult r = nms_circle(boxes, scores, radius, limits, buf.scratch(), buf.keep);
  EXPECT_EQ(r.status, Status::ok);
  return {buf.keep.begin(), buf.keep.begin() + static_cast<std::ptrdiff_t>(r.kept)};
}

// The textbook algorithm, written separately with a stable sort and no early exits.
template <typename Overlap>
std::vector<std::int32_t> reference(std::span<const float> scores, NmsLimits limits,
                                    Overlap overlap) {
  std::vector<std::int32_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return scores[static_cast<std::size_t>(a)] > scores[static_cast<std::size_t>(b)];
  });
  order.resize(std::min(order.size(), limits.pre_max));
  std::vector<std::int32_t> keep;
  for (const std::int32_t i : order) {
    bool suppressed = false;
    for (const std::int32_t k : keep) {
      suppressed = suppressed || overlap(k, i);
    }
    if (!suppressed) {
      keep.push_back(i);
    }
  }
  keep.resize(std::min(keep.size(), limits.post_max));
  return keep;
}

constexpr NmsLimits kAll{1U << 20, 1U << 20};

TEST(NmsTest, HandMadeRotatedCase) {
  // 0 and 1 overlap with IoU 1/3; 2 is far away; 3 is a near copy of 2 with a lower score.
  const Box boxes[] = {{0, 0, 0, 4, 2, 1, 0},
                       {2, 0, 0, 4, 2, 1, 0},
                       {20, 5, 0, 4, 2, 1, 0.5F},
                       {20.1F, 5, 0, 4, 2, 1, 0.52F}};
  const float scores[] = {0.9F, 0.8F, 0.7F, 0.75F};
  EXPECT_EQ(run_bev(boxes, scores, 0.3F, kAll), (std::vector<std::int32_t>{0, 3}));
  EXPECT_EQ(run_bev(boxes, scores, 0.5F, kAll), (std::vector<std::int32_t>{0, 1, 3}));
  EXPECT_EQ(run_bev(boxes, scores, 0.99F, kAll), (std::vector<std::int32_t>{0, 1, 3, 2}));
  // pre_max 2 looks at 0 and 1 only; post_max 1 keeps the best.
  EXPECT_EQ(run_bev(boxes, scores, 0.99F, {2, 10}), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(run_bev(boxes, scores, 0.99F, {10, 1}), (std::vector<std::int32_t>{0}));
  EXPECT_EQ(run_bev(boxes, scores, 0.99F, {10, 0}), (std::vector<std::int32_t>{}));
}

TEST(NmsTest, HandMadeCircleCase) {
  const Box boxes[] = {{0, 0, 0, 4, 2, 1, 0},
                       {0.5F, 0.5F, 0, 1, 1, 1, 0},
                       {3, 0, 0, 4, 2, 1, 0},
                       {1, 0, 0, 4, 2, 1, 0}};
  const float scores[] = {0.6F, 0.9F, 0.5F, 0.4F};
  // Radius 1: box 1 (best) removes 0 (0.71 m away) and 3 (0.71 m); 2 is 2.5 m from 1.
  EXPECT_EQ(run_circle(boxes, scores, 1.0F, kAll), (std::vector<std::int32_t>{1, 2}));
  // Distance equal to the radius suppresses: box 3 is exactly 1 m from box 0.
  const float scores2[] = {0.9F, 0.0F, 0.0F, 0.8F};
  const Box pair[] = {boxes[0], boxes[3]};
  const float pair_scores[] = {scores2[0], scores2[3]};
  EXPECT_EQ(run_circle(pair, pair_scores, 1.0F, kAll), (std::vector<std::int32_t>{0}));
  EXPECT_EQ(run_circle(pair, pair_scores, 0.99F, kAll), (std::vector<std::int32_t>{0, 1}));
}

TEST(NmsTest, TiesGoToTheLowerIndexAndNanScoresRankLast) {
  const Box boxes[] = {{0, 0, 0, 2, 2, 1, 0}, {0, 0, 0, 2, 2, 1, 0}, {10, 0, 0, 2, 2, 1, 0}};
  const float tied[] = {0.5F, 0.5F, 0.5F};
  EXPECT_EQ(run_bev(boxes, tied, 0.5F, kAll), (std::vector<std::int32_t>{0, 2}));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float with_nan[] = {nan, 0.1F, nan};
  EXPECT_EQ(run_bev(boxes, with_nan, 0.5F, kAll), (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(run_circle(boxes, with_nan, 1.0F, kAll), (std::vector<std::int32_t>{1, 2}));
}

TEST(NmsTest, NoBoxes) {
  Buffers buf(0);
  const NmsResult r = nms_bev({}, {}, 0.5F, kAll, buf.scratch(), buf.keep);
  EXPECT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.kept, 0U);
  const NmsResult c = nms_circle({}, {}, 1.0F, kAll, buf.scratch(), buf.keep);
  EXPECT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.kept, 0U);
}

TEST(NmsTest, ReportsWrongSizes) {
  const Box boxes[] = {{0, 0, 0, 2, 2, 1, 0}, {5, 0, 0, 2, 2, 1, 0}};
  const float scores[] = {0.5F, 0.4F};
  Buffers buf(2);
  EXPECT_EQ(nms_bev(boxes, std::span(scores, 1), 0.5F, kAll, buf.scratch(), buf.keep).status,
            Status::size_mismatch);
  EXPECT_EQ(
      nms_bev(boxes, scores, 0.5F, kAll, {std::span(buf.order).first(1), buf.footprints}, buf.keep)
          .status,
      Status::scratch_too_small);
  EXPECT_EQ(
      nms_bev(boxes, scores, 0.5F, kAll, {buf.order, std::span(buf.footprints).first(1)}, buf.keep)
          .status,
      Status::scratch_too_small);
  EXPECT_EQ(nms_bev(boxes, scores, 0.5F, {1, 1}, {buf.order, std::span(buf.footprints).first(1)},
                    std::span(buf.keep).first(1))
                .status,
            Status::ok);
  EXPECT_EQ(
      nms_circle(boxes, scores, 1.0F, kAll, buf.scratch(), std::span(buf.keep).first(1)).status,
      Status::output_too_small);
}

class NmsLargeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Rng rng(777);
    for (int i = 0; i < 10000; ++i) {
      boxes_.push_back(random_box(rng, 40.0));  // dense: many overlaps per box
      scores_.push_back(rng.uniformf(0.0, 1.0));
      footprints_.push_back(bev_footprint(boxes_.back()));
    }
  }
  // The reference reuses the footprint IoU (tested on its own) so that it stays fast enough
  // under qemu and the sanitizers; what it checks independently is the suppression logic.
  bool overlaps(std::int32_t a, std::int32_t b, float threshold) const {
    return iou(footprints_[static_cast<std::size_t>(a)], footprints_[static_cast<std::size_t>(b)]) >
           threshold;
  }
  std::vector<Box> boxes_;
  std::vector<BevFootprint> footprints_;
  std::vector<float> scores_;
};

TEST_F(NmsLargeTest, RotatedMatchesReferenceOnTenThousandBoxes) {
  const float threshold = 0.1F;
  const NmsLimits limits{10000, 10000};
  const auto got = run_bev(boxes_, scores_, threshold, limits);
  const auto want = reference(
      scores_, limits, [&](std::int32_t a, std::int32_t b) { return overlaps(a, b, threshold); });
  EXPECT_EQ(got, want);
  EXPECT_LT(got.size(), 9000U) << "the scene should be dense enough to suppress";
  EXPECT_GT(got.size(), 100U);
  // With top-K on both sides.
  const NmsLimits tight{4096, 500};
  EXPECT_EQ(run_bev(boxes_, scores_, threshold, tight),
            reference(scores_, tight,
                      [&](std::int32_t a, std::int32_t b) { return overlaps(a, b, threshold); }));
}

TEST_F(NmsLargeTest, CircleMatchesReferenceOnTenThousandBoxes) {
  const float radius = 1.5F;
  const NmsLimits limits{10000, 10000};
  const auto got = run_circle(boxes_, scores_, radius, limits);
  const auto want = reference(scores_, limits, [&](std::int32_t a, std::int32_t b) {
    const Box& p = boxes_[static_cast<std::size_t>(a)];
    const Box& q = boxes_[static_cast<std::size_t>(b)];
    const double dx = static_cast<double>(p.x) - q.x;
    const double dy = static_cast<double>(p.y) - q.y;
    return std::sqrt(dx * dx + dy * dy) <= radius;
  });
  EXPECT_EQ(got, want);
  EXPECT_LT(got.size(), 9000U);
}

}  // namespace
}  // namespace mixsup::geometry
