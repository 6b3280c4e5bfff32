// Pre- and post-processing run on the runtime's hot path: neither may touch the heap.

#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/anchor_decode.hpp"
#include "mixsup/detectors/clean.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/detectors/pillarize.hpp"
#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/heap_counting_test.hpp"

namespace mixsup::detectors {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::HeapCounts;
using DetectorsAllocTest = mixsup::testing::HeapCountingTest;

TEST_F(DetectorsAllocTest, CounterSeesHeapCalls) {
  HeapCounts c;
  {
    CountHeapCalls scope;
    void* m = std::malloc(32);
    mixsup::testing::escape(m);
    std::free(m);
    c = scope.counts();
  }
  EXPECT_EQ(c.allocations, 1U);
}

TEST_F(DetectorsAllocTest, PillarizeAndDecodeAllocateNothing) {
  const Config config;  // the default detector's grid and capacities
  const PillarBufferSizes s = pillar_buffer_sizes(config);
  std::vector<float> features(s.features);
  std::vector<std::int32_t> pillar_of_point(s.pillar_of_point);
  std::vector<nn::BevCoord> coords(s.coords);
  std::vector<std::int32_t> cells(s.cell_to_pillar);
  std::vector<float> sums(s.pillar_sums);
  reset_cells(cells);
  std::vector<geometry::Point> points;
  for (int i = 0; i < 20000; ++i) {  // a spiral over the grid, some outside it
    const float a = 0.01F * static_cast<float>(i);
    points.push_back({30.0F + 0.0015F * static_cast<float>(i) * std::cos(a),
                      0.0015F * static_cast<float>(i) * std::sin(a), -1.0F, 0.5F});
  }

  const std::ptrdiff_t h = config.head_height();
  const std::ptrdiff_t w = config.head_width();
  nn::AlignedBuffer heat(static_cast<std::size_t>(h * w * kNumClasses));
  nn::AlignedBuffer reg(static_cast<std::size_t>(h * w * kRegressionChannels));
  for (std::size_t i = 0; i < heat.size(); ++i) {  // a dense field of peaks, many above 0.1
    heat[i] = std::sin(0.37F * static_cast<float>(i)) * 3.0F;
  }
  for (std::size_t i = 0; i < reg.size(); ++i) {
    reg[i] = 0.3F * std::cos(0.11F * static_cast<float>(i));
  }
  nn::ConstTensor ht;
  nn::ConstTensor rt;
  ASSERT_EQ(nn::make_view(std::as_const(heat).span(), {1, h, w, kNumClasses}, ht), nn::Status::ok);
  ASSERT_EQ(nn::make_view(std::as_const(reg).span(), {1, h, w, kRegressionChannels}, rt),
            nn::Status::ok);
  const std::size_t n = decode_scratch_sizes(config).candidates;
  std::vector<float> logits(n), scores(n);
  std::vector<std::int32_t> classes(n), pixels(n), order(n), nms_order(n), keep(n);
  std::vector<geometry::Box> boxes(n);
  std::vector<geometry::BevFootprint> footprints(n);
  std::vector<Detection> out(static_cast<std::size_t>(config.decode.post_max));

  // The output cleaning as the node runs it (every step switched on).
  const CleanOptions clean{
      .min_score = 0.3F, .duplicate_distance = 0.5F, .duplicate_iou = 0.5F, .max_objects = 20};

  HeapCounts counts;
  PillarStats ps;
  DecodeResult dr;
  std::size_t cleaned = 0;
  CleanStats cs;
  {
    CountHeapCalls scope;
    for (int rep = 0; rep < 3; ++rep) {
      ps = pillarize(config, points, {features, pillar_of_point, coords, cells, sums});
      dr =
          decode(config, ht, rt,
                 {logits, classes, pixels, order, boxes, scores, nms_order, keep, footprints}, out);
      cleaned = clean_detections(std::span(out.data(), dr.count), clean, cs);
    }
    counts = scope.counts();
  }
  EXPECT_EQ(counts.allocations, 0U);
  EXPECT_EQ(counts.frees, 0U);
  EXPECT_GT(ps.pillars, 1000);
  EXPECT_GT(dr.candidates, n) << "the pre_max cut must have been exercised";
  EXPECT_GT(dr.count, 0U);
  EXPECT_GT(cleaned, 0U);
  EXPECT_LE(cleaned, dr.count);
}

TEST_F(DetectorsAllocTest, AnchorDecodeAllocatesNothing) {
  Config config;  // the default grid: 80 x 80 cells of 6 anchors
  config.architecture = Architecture::anchor_pillar;
  config.backbone.direction_bins = 2;
  const std::ptrdiff_t h = config.head_height();
  const std::ptrdiff_t w = config.head_width();
  nn::AlignedBuffer cls(static_cast<std::size_t>(h * w * kAnchorsPerCell));
  nn::AlignedBuffer res(static_cast<std::size_t>(h * w * kAnchorsPerCell * kAnchorResiduals));
  nn::AlignedBuffer dir(static_cast<std::size_t>(h * w * kAnchorsPerCell * 2));
  for (std::size_t i = 0; i < cls.size(); ++i) {  // many anchors above the threshold
    cls[i] = std::sin(0.37F * static_cast<float>(i)) * 3.0F;
  }
  for (std::size_t i = 0; i < res.size(); ++i) {
    res[i] = 0.3F * std::cos(0.11F * static_cast<float>(i));
  }
  for (std::size_t i = 0; i < dir.size(); ++i) {
    dir[i] = std::sin(0.23F * static_cast<float>(i));
  }
  nn::ConstTensor ct;
  nn::ConstTensor rt;
  nn::ConstTensor dt;
  ASSERT_EQ(nn::make_view(std::as_const(cls).span(), {1, h, w, kAnchorsPerCell}, ct),
            nn::Status::ok);
  ASSERT_EQ(
      nn::make_view(std::as_const(res).span(), {1, h, w, kAnchorsPerCell * kAnchorResiduals}, rt),
      nn::Status::ok);
  ASSERT_EQ(nn::make_view(std::as_const(dir).span(), {1, h, w, kAnchorsPerCell * 2}, dt),
            nn::Status::ok);
  const std::size_t n = decode_scratch_sizes(config).candidates;
  std::vector<float> logits(n), scores(n);
  std::vector<std::int32_t> classes(n), pixels(n), order(n), nms_order(n), keep(n);
  std::vector<geometry::Box> boxes(n);
  std::vector<geometry::BevFootprint> footprints(n);
  std::vector<Detection> out(static_cast<std::size_t>(config.decode.post_max));
  HeapCounts counts;
  DecodeResult dr;
  {
    CountHeapCalls scope;
    for (int rep = 0; rep < 3; ++rep) {
      dr = decode_anchors(
          config, ct, rt, dt,
          {logits, classes, pixels, order, boxes, scores, nms_order, keep, footprints}, out);
    }
    counts = scope.counts();
  }
  EXPECT_EQ(counts.allocations, 0U);
  EXPECT_EQ(counts.frees, 0U);
  EXPECT_EQ(dr.status, nn::Status::ok);
  EXPECT_GT(dr.candidates, n) << "the pre_max cut must have been exercised";
  EXPECT_GT(dr.count, 0U);
}

}  // namespace
}  // namespace mixsup::detectors
