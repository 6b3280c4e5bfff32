// The same scene in the layouts of Autoware, Velodyne, Ouster and PCL reads as the same points
// as mixsup's float layout after the documented intensity conversion, in either byte order.

#include "driver_layouts.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"

namespace mixsup::dds {
namespace {

using testing::driver_layouts;
using testing::make_driver_cloud;
using testing::ScenePoint;

std::vector<ScenePoint> scene(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> xy(-60.0F, 60.0F);
  std::uniform_real_distribution<float> z(-3.0F, 2.0F);
  std::vector<ScenePoint> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Every reflectance code, 0 and 255 included.
    points[i] = {xy(rng), xy(rng), z(rng), static_cast<std::uint8_t>(i % 256)};
  }
  return points;
}

std::vector<geometry::Point> read_all(const PointCloud2Msg& msg, const IntensityOptions& options,
                                      ReadStats& stats) {
  CloudLayout layout;
  EXPECT_EQ(parse_layout(msg, 1'000'000, layout, options), CloudFault::none);
  std::vector<geometry::Point> out(msg.width);
  out.resize(read_points(msg, layout, out, stats));
  return out;
}

TEST(DdsDriverLayouts, EveryLayoutReadsAsTheFloatReference) {
  const auto points = scene(1024, 19);
  std::vector<geometry::Point> reference(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    reference[i] = {points[i].x, points[i].y, points[i].z, testing::reflectance(points[i].k)};
  }
  for (const testing::DriverLayout& layout : driver_layouts()) {
    for (const bool big : {false, true}) {
      SCOPED_TRACE(layout.name + (big ? " big-endian" : " little-endian"));
      Sample<PointCloud2Msg> msg;
      make_driver_cloud(msg.get(), layout, points, big);
      ReadStats stats;
      const auto got = read_all(msg.get(), layout.options, stats);
      ASSERT_EQ(got.size(), reference.size());
      EXPECT_EQ(stats.non_finite, 0U);
      EXPECT_EQ(stats.intensity_clamped, 0U);
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].x, reference[i].x) << i;
        ASSERT_EQ(got[i].y, reference[i].y) << i;
        ASSERT_EQ(got[i].z, reference[i].z) << i;
        if (layout.tolerance == 0.0F) {
          ASSERT_EQ(got[i].intensity, reference[i].intensity) << i;
        } else {
          ASSERT_NEAR(got[i].intensity, reference[i].intensity, layout.tolerance) << i;
        }
        ASSERT_GE(got[i].intensity, 0.0F);
        ASSERT_LE(got[i].intensity, 1.0F);
      }
    }
  }
}

TEST(DdsDriverLayouts, WithoutTheDriversOptionsTheIntensityIsWrongAndCounted) {
  // What the issue saw: a Velodyne float 0..255 read as reflectance clamps to 1 (counted), and
  // an Ouster cloud read by its default field takes the photon count.
  const auto points = scene(256, 7);
  for (const testing::DriverLayout& layout : driver_layouts()) {
    if (layout.options.scale == 0.0F && layout.options.field.empty()) {
      continue;  // the defaults are right for this layout
    }
    SCOPED_TRACE(layout.name);
    Sample<PointCloud2Msg> msg;
    make_driver_cloud(msg.get(), layout, points, false);
    ReadStats stats;
    (void)read_all(msg.get(), {}, stats);
    EXPECT_GT(stats.intensity_clamped, 200U);
  }
}

TEST(DdsDriverLayouts, AutowareUint8IsNotPassedThroughRaw) {
  // The bug: 0..255 reached the model. Now 255 reads as 1 and 0 as 0.
  const std::vector<ScenePoint> points = {{1, 2, 3, 255}, {1, 2, 3, 0}, {1, 2, 3, 128}};
  Sample<PointCloud2Msg> msg;
  make_driver_cloud(msg.get(), driver_layouts()[1], points, false);
  ASSERT_EQ(driver_layouts()[1].name, "Autoware PointXYZIRC");
  ReadStats stats;
  const auto got = read_all(msg.get(), {}, stats);
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got[0].intensity, 1.0F);
  EXPECT_EQ(got[1].intensity, 0.0F);
  EXPECT_NEAR(got[2].intensity, 128.0F / 255.0F, 1e-7F);
}

}  // namespace
}  // namespace mixsup::dds
