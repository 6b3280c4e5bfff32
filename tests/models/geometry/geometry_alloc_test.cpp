// The geometry functions run on the runtime's hot path: none of them may touch the heap. The
// counter interposes the allocator of this binary; the controls show that it sees every kind
// of heap call, so a zero below means something.

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"
#include "mixsup/geometry/nms.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/heap_counting_test.hpp"

#include "random_boxes.hpp"

namespace mixsup::geometry {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::HeapCounts;

using mixsup::testing::escape;

using GeometryAllocTest = mixsup::testing::HeapCountingTest;

TEST_F(GeometryAllocTest, CounterSeesEveryKindOfHeapCall) {
  HeapCounts c;
  {
    CountHeapCalls scope;
    void* m = std::malloc(64);
    escape(m);
    m = std::realloc(m, 4096);
    escape(m);
    std::free(m);
    void* z = std::calloc(4, 16);
    escape(z);
    std::free(z);
    void* a = std::aligned_alloc(64, 128);
    escape(a);
    std::free(a);
    auto* i = new int(3);
    escape(i);
    delete i;
    auto* arr = new double[9];
    escape(arr);
    delete[] arr;
    std::vector<float> v(1000);
    escape(v.data());
    std::string s(200, 'x');
    escape(s.data());
    c = scope.counts();
  }
  EXPECT_EQ(c.allocations, 8U);  // malloc, realloc, calloc, aligned_alloc, 2 new, vector, string
  EXPECT_EQ(c.frees, 5U);        // the vector and string are still alive at counts()
}

TEST_F(GeometryAllocTest, CountsOnlyInsideTheScope) {
  auto* before = new int(1);
  escape(before);
  HeapCounts c;
  {
    CountHeapCalls scope;
    c = scope.counts();
  }
  delete before;
  EXPECT_EQ(c.total(), 0U);
}

TEST_F(GeometryAllocTest, EveryGeometryFunctionIsAllocationFree) {
  testing::Rng rng(5);
  std::vector<Box> boxes;
  std::vector<float> scores;
  std::vector<Point> points;
  for (int i = 0; i < 512; ++i) {
    boxes.push_back(testing::random_box(rng, 20.0));
    scores.push_back(rng.uniformf(0.0, 1.0));
  }
  for (int i = 0; i < 4096; ++i) {
    points.push_back(testing::random_point(rng, 20.0));
  }
  std::vector<float> matrix(boxes.size() * 64);
  std::vector<std::int32_t> order(boxes.size());
  std::vector<BevFootprint> footprints(boxes.size());
  std::vector<std::int32_t> keep(boxes.size());
  std::vector<std::uint8_t> mask(points.size());
  std::vector<std::int32_t> owner(points.size());
  std::vector<std::int32_t> counts(boxes.size());
  const std::span<const Box> gt = std::span<const Box>(boxes).first(64);

  HeapCounts c;
  std::size_t kept = 0;
  float sink = 0.0F;
  {
    CountHeapCalls scope;
    sink += iou_bev(boxes[0], boxes[1]) + iou_3d(boxes[0], boxes[1]) +
            iou_bev_nearest(boxes[0], boxes[1]);
    sink += static_cast<float>(check_boxes(boxes).index);
    sink += normalize_yaw(7.0F) + bev_corners(boxes[2])[0].x + corners_3d(boxes[3])[7].z;
    EXPECT_EQ(iou_bev_matrix(boxes, gt, matrix), Status::ok);
    EXPECT_EQ(iou_3d_matrix(boxes, gt, matrix), Status::ok);
    EXPECT_EQ(iou_bev_nearest_matrix(boxes, gt, matrix), Status::ok);
    kept += nms_bev(boxes, scores, 0.2F, {512, 100}, {order, footprints}, keep).kept;
    kept += nms_bev(boxes, scores, 0.2F, {300, 512}, {order, footprints}, keep).kept;
    kept += nms_circle(boxes, scores, 1.0F, {512, 100}, {order, footprints}, keep).kept;
    EXPECT_EQ(points_in_box(points, boxes[0], Region::box3d, 0.1F, mask), Status::ok);
    EXPECT_EQ(assign_points_to_boxes(points, boxes, Region::bev, 0.0F, owner), Status::ok);
    EXPECT_EQ(count_points_in_boxes(points, boxes, Region::box3d, 0.0F, counts), Status::ok);
    c = scope.counts();
  }
  EXPECT_EQ(c.allocations, 0U);
  EXPECT_EQ(c.frees, 0U);
  EXPECT_GT(kept, 0U);
  escape(&sink);
}

}  // namespace
}  // namespace mixsup::geometry
