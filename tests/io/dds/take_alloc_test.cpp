// Heap calls this thread makes inside Cyclone's write and take, with pre-sized samples, after
// a warm-up round. The write's numbers are facts about Cyclone 0.10.2 (it allocates the
// serialised sample), recorded, not asserted; the take's are what mixsup's pre-sizing controls:
// none at all, against a positive control that takes into an empty sample.

#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/testing/heap_counting_test.hpp"
#include "mixsup/testing/threads.hpp"

#include "dds_loop.hpp"
#include "driver_layouts.hpp"

namespace mixsup::dds {
namespace {

class DdsTakeHeap : public mixsup::testing::HeapCountingTest {};

TEST_F(DdsTakeHeap, CountsHeapCallsOfWriteAndTake) {
  MIXSUP_REQUIRE_THREADS();
  constexpr std::size_t kPoints = 100'000;
  testing::Loop loop;
  ASSERT_EQ(loop.open(Sample<PointCloud2Msg>::descriptor(), "alloc", QosSpec{true, 1}), "");
  Sample<PointCloud2Msg> out;
  ASSERT_TRUE(reserve_point_cloud(out.get(), kPoints));
  Sample<PointCloud2Msg> in;
  ASSERT_TRUE(reserve_point_cloud(in.get(), kPoints));
  std::vector<geometry::Point> points(kPoints, geometry::Point{1.0F, 2.0F, 3.0F, 4.0F});
  ASSERT_EQ(fill_cloud(points, 0, "lidar_top", out.get()), kPoints);
  ASSERT_TRUE(loop.writer.write(out.ptr()).ok());
  ASSERT_TRUE(loop.take_valid(in.ptr()));  // warm-up

  for (int round = 0; round < 3; ++round) {
    mixsup::testing::HeapCounts write_counts;
    {
      mixsup::testing::CountHeapCalls count;
      const DdsError e = loop.writer.write(out.ptr());
      write_counts = count.counts();
      ASSERT_TRUE(e.ok());
    }
    ASSERT_TRUE(loop.reader.wait(5'000'000'000));
    mixsup::testing::HeapCounts take_counts;
    dds_sample_info_t info{};
    int taken = 0;
    {
      mixsup::testing::CountHeapCalls count;
      taken = loop.reader.take_one(in.ptr(), info);
      take_counts = count.counts();
    }
    ASSERT_EQ(taken, 1);
    ASSERT_TRUE(info.valid_data);
    std::printf(
        "round %d, 1.6 MB PointCloud2: write %llu allocations %llu frees; "
        "take %llu allocations %llu frees\n",
        round, static_cast<unsigned long long>(write_counts.allocations),
        static_cast<unsigned long long>(write_counts.frees),
        static_cast<unsigned long long>(take_counts.allocations),
        static_cast<unsigned long long>(take_counts.frees));
    EXPECT_EQ(take_counts.allocations, 0U) << "round " << round;
    RecordProperty("take_allocations_round" + std::to_string(round),
                   static_cast<int>(take_counts.allocations));
    RecordProperty("write_allocations_round" + std::to_string(round),
                   static_cast<int>(write_counts.allocations));
  }

  // Positive control: the same take into a sample nobody pre-sized allocates its buffers.
  Sample<PointCloud2Msg> empty;
  ASSERT_TRUE(loop.writer.write(out.ptr()).ok());
  ASSERT_TRUE(loop.reader.wait(5'000'000'000));
  dds_sample_info_t info{};
  mixsup::testing::HeapCounts control;
  {
    mixsup::testing::CountHeapCalls count;
    ASSERT_EQ(loop.reader.take_one(empty.ptr(), info), 1);
    control = count.counts();
  }
  std::printf("take into an empty sample: %llu allocations\n",
              static_cast<unsigned long long>(control.allocations));
  EXPECT_GE(control.allocations, 6U);  // data, fields, four names, frame_id
}

// The reader's own code on a driver layout: layout check with intensity options, conversion,
// clamping and culling to a grid touch no heap (no DDS here: runs under qemu as well).
TEST_F(DdsTakeHeap, ParseLayoutAndReadPointsAllocateNothing) {
  const testing::DriverLayout autoware = testing::driver_layouts()[1];
  const testing::DriverLayout ouster = testing::driver_layouts()[5];
  ASSERT_EQ(autoware.name, "Autoware PointXYZIRC");
  ASSERT_EQ(ouster.name, "Ouster (ring UINT16)");
  std::vector<testing::ScenePoint> scene;
  for (int i = 0; i < 20'000; ++i) {
    const auto f = static_cast<float>(i);
    scene.push_back({0.01F * f - 50.0F, 0.003F * f - 30.0F, -1.0F, static_cast<std::uint8_t>(i)});
  }
  Sample<PointCloud2Msg> a;
  testing::make_driver_cloud(a.get(), autoware, scene, false);
  Sample<PointCloud2Msg> b;
  testing::make_driver_cloud(b.get(), ouster, scene, true);
  std::vector<geometry::Point> out(4'000);  // fewer than the 6,912 in-grid points
  const PointBox grid{.x_min = 0.0F,
                      .x_max = 69.12F,
                      .y_min = -39.68F,
                      .y_max = 39.68F,
                      .z_min = -3.0F,
                      .z_max = 1.0F};
  ReadStats sa;
  ReadStats sb;
  CloudFault fa = CloudFault::empty_fields;
  CloudFault fb = CloudFault::empty_fields;
  CloudFault fc = CloudFault::none;
  mixsup::testing::HeapCounts counts;
  {
    mixsup::testing::CountHeapCalls count;
    CloudLayout layout;
    fa = parse_layout(a.get(), 1'000'000, layout, {.scale = 0.5F / 255.0F});
    (void)read_points(a.get(), layout, grid, out, sa);
    fb = parse_layout(b.get(), 1'000'000, layout, {.field = "reflectivity"});
    (void)read_points(b.get(), layout, grid, out, sb);
    fc = parse_layout(b.get(), 1'000'000, layout,
                      {.field = "signal", .missing = MissingIntensity::refuse});
    counts = count.counts();
  }
  EXPECT_EQ(counts.allocations, 0U);
  EXPECT_EQ(counts.frees, 0U);
  EXPECT_EQ(fa, CloudFault::none);
  EXPECT_EQ(fb, CloudFault::none);
  EXPECT_EQ(fc, CloudFault::missing_intensity);
  EXPECT_GT(sa.outside, 0U);
  EXPECT_GT(sa.over_capacity, 0U);
  EXPECT_GT(sb.written, 0U);
}

}  // namespace
}  // namespace mixsup::dds
