#include "mixsup/dds/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/sample.hpp"

#include "cloud_builder.hpp"

namespace mixsup::dds {
namespace {

using testing::FieldSpec;
using testing::make_standard_cloud;
using testing::set_data_size;
using testing::set_fields;
using testing::store_value;

constexpr std::uint64_t kCap = 1'000'000;

std::vector<geometry::Point> some_points(std::size_t n) {
  std::vector<geometry::Point> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = static_cast<float>(i);
    // Intensity in [0, 1], the model's convention: float intensity passes through unchanged.
    points[i] = {0.5F * f - 3.0F, -0.25F * f, 0.125F * f + 1.0F,
                 static_cast<float>(i % 200) / 200.0F};
  }
  return points;
}

bool same_bits(const geometry::Point& a, const geometry::Point& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

TEST(DdsCloudLayout, ParsesTheStandardCloud) {
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), some_points(10));
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  EXPECT_EQ(layout.x_offset, 0U);
  EXPECT_EQ(layout.y_offset, 4U);
  EXPECT_EQ(layout.z_offset, 8U);
  EXPECT_EQ(layout.intensity_offset, 12U);
  EXPECT_EQ(layout.intensity_type, point_field::kFloat32);
  EXPECT_EQ(layout.points(), 10U);
  EXPECT_FALSE(layout.swap);
}

// One crafted message per fault.
struct FaultCase {
  const char* what;
  CloudFault expected;
  void (*mutate)(PointCloud2Msg&);
};

const FaultCase kFaultCases[] = {
    {"no fields", CloudFault::empty_fields, [](PointCloud2Msg& m) { m.fields._length = 0; }},
    {"no z", CloudFault::missing_xyz,
     [](PointCloud2Msg& m) {
       set_fields(m, {{"x", 0, point_field::kFloat32}, {"y", 4, point_field::kFloat32}});
     }},
    {"float64 x", CloudFault::bad_xyz_type,
     [](PointCloud2Msg& m) { m.fields._buffer[0].datatype = point_field::kFloat64; }},
    {"x count 3", CloudFault::bad_xyz_type,
     [](PointCloud2Msg& m) { m.fields._buffer[0].count = 3; }},
    {"intensity datatype 9", CloudFault::bad_intensity_type,
     [](PointCloud2Msg& m) { m.fields._buffer[3].datatype = 9; }},
    {"intensity count 0", CloudFault::bad_intensity_type,
     [](PointCloud2Msg& m) { m.fields._buffer[3].count = 0; }},
    {"intensity past the step", CloudFault::field_past_point_step,
     [](PointCloud2Msg& m) { m.fields._buffer[3].offset = 14; }},
    {"z overlaps y", CloudFault::fields_overlap,
     [](PointCloud2Msg& m) { m.fields._buffer[2].offset = 6; }},
    {"point_step 0", CloudFault::zero_point_step, [](PointCloud2Msg& m) { m.point_step = 0; }},
    {"row_step short", CloudFault::row_step_short, [](PointCloud2Msg& m) { m.row_step -= 1; }},
    {"data short", CloudFault::data_short, [](PointCloud2Msg& m) { m.data._length -= 1; }},
    {"too many points", CloudFault::too_many_points,
     [](PointCloud2Msg& m) {
       m.height = 2'000;
       m.width = 1'000;
     }},
    {"size beyond a sequence", CloudFault::size_overflow,
     [](PointCloud2Msg& m) {
       m.width = 1U << 20;
       m.height = 1U << 12;
       m.row_step = 16U << 20;
     }},
};

TEST(DdsCloudLayout, ReportsEveryFault) {
  std::vector<bool> seen(static_cast<std::size_t>(CloudFault::missing_intensity) + 1, false);
  seen[0] = true;
  for (const FaultCase& c : kFaultCases) {
    Sample<PointCloud2Msg> msg;
    make_standard_cloud(msg.get(), some_points(8));
    c.mutate(msg.get());
    CloudLayout layout;
    const std::uint64_t cap =
        c.expected == CloudFault::size_overflow ? std::numeric_limits<std::uint64_t>::max() : kCap;
    EXPECT_EQ(parse_layout(msg.get(), cap, layout), c.expected) << c.what;
    seen[static_cast<std::size_t>(c.expected)] = true;
  }
  {  // the one fault that depends on the options: no intensity field while refusing
    Sample<PointCloud2Msg> msg;
    make_standard_cloud(msg.get(), some_points(8));
    msg->fields._length = 3;
    CloudLayout layout;
    EXPECT_EQ(parse_layout(msg.get(), kCap, layout, {.missing = MissingIntensity::refuse}),
              CloudFault::missing_intensity);
    seen[static_cast<std::size_t>(CloudFault::missing_intensity)] = true;
  }
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_TRUE(seen[i]) << "no test case for " << to_string(static_cast<CloudFault>(i));
  }
}

TEST(DdsCloudLayout, NamesEveryFault) {
  for (int i = 0; i <= static_cast<int>(CloudFault::missing_intensity); ++i) {
    EXPECT_STRNE(to_string(static_cast<CloudFault>(i)), "unknown");
  }
}

TEST(DdsCloudLayout, LargestDeclaredSizeDoesNotWrap) {
  // Every size is a product of two 32-bit fields, so it fits uint64 exactly: the largest
  // possible row_step * height must be refused as too big for a sequence, not wrap to small.
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), some_points(4));
  msg->width = std::numeric_limits<std::uint32_t>::max() / 16;
  msg->height = std::numeric_limits<std::uint32_t>::max();
  msg->row_step = std::numeric_limits<std::uint32_t>::max();
  CloudLayout layout;
  EXPECT_EQ(parse_layout(msg.get(), std::numeric_limits<std::uint64_t>::max(), layout),
            CloudFault::size_overflow);
}

// Big-endian, float64 intensity first, padding inside each point and after each row.
void make_padded_big_endian(PointCloud2Msg& msg, const std::vector<geometry::Point>& points,
                            std::uint32_t width, std::uint32_t height) {
  set_fields(msg, {{"intensity", 0, point_field::kFloat64},
                   {"ring", 8, point_field::kUint16},
                   {"x", 12, point_field::kFloat32},
                   {"y", 16, point_field::kFloat32},
                   {"z", 24, point_field::kFloat32}});
  msg.point_step = 32;
  msg.width = width;
  msg.height = height;
  msg.row_step = width * 32 + 24;  // 24 bytes of row padding
  msg.is_bigendian = true;
  set_data_size(msg, msg.row_step * height);
  for (std::uint32_t r = 0; r < height; ++r) {
    for (std::uint32_t c = 0; c < width; ++c) {
      const geometry::Point& p = points[r * width + c];
      std::uint8_t* base = msg.data._buffer + r * msg.row_step + c * 32;
      store_value(base + 0, double{p.intensity}, true);
      store_value(base + 8, std::uint16_t{7}, true);
      store_value(base + 12, p.x, true);
      store_value(base + 16, p.y, true);
      store_value(base + 24, p.z, true);
    }
    std::memset(msg.data._buffer + r * msg.row_step + width * 32, 0xAB, 24);
  }
}

TEST(DdsReadPoints, BigEndianPaddedCloudGivesTheSamePoints) {
  const auto points = some_points(12);
  Sample<PointCloud2Msg> msg;
  make_padded_big_endian(msg.get(), points, 4, 3);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  EXPECT_EQ(layout.swap, !testing::host_big_endian());
  std::vector<geometry::Point> out(12);
  std::size_t non_finite = 99;
  ASSERT_EQ(read_points(msg.get(), layout, out, non_finite), 12U);
  EXPECT_EQ(non_finite, 0U);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_TRUE(same_bits(out[i], points[i])) << i;
  }
}

// One point with the given intensity field (unaligned on purpose), read with `options`.
template <class T>
geometry::Point read_one(std::uint8_t datatype, T value, const IntensityOptions& options,
                         ReadStats& stats, bool big_endian = testing::host_big_endian()) {
  Sample<PointCloud2Msg> msg;
  set_fields(msg.get(), {{"x", 0, point_field::kFloat32},
                         {"y", 4, point_field::kFloat32},
                         {"z", 8, point_field::kFloat32},
                         {"intensity", 13, datatype}});
  msg->point_step = 24;
  msg->width = 1;
  msg->height = 1;
  msg->row_step = 24;
  msg->is_bigendian = big_endian;
  set_data_size(msg.get(), 24);
  store_value(msg->data._buffer + 0, 1.0F, msg->is_bigendian);
  store_value(msg->data._buffer + 4, 2.0F, msg->is_bigendian);
  store_value(msg->data._buffer + 8, 3.0F, msg->is_bigendian);
  store_value(msg->data._buffer + 13, value, msg->is_bigendian);
  CloudLayout layout;
  geometry::Point p{-1, -1, -1, -1};
  EXPECT_EQ(parse_layout(msg.get(), kCap, layout, options), CloudFault::none);
  EXPECT_EQ(read_points(msg.get(), layout, std::span(&p, 1), stats), 1U);
  EXPECT_EQ(p.x, 1.0F);
  EXPECT_EQ(p.z, 3.0F);
  return p;
}

template <class T>
void check_intensity_type(std::uint8_t datatype, T value, float expected,
                          const IntensityOptions& options = {}) {
  for (const bool big_endian : {false, true}) {
    ReadStats stats;
    const geometry::Point p = read_one(datatype, value, options, stats, big_endian);
    EXPECT_EQ(p.intensity, expected) << int{datatype} << (big_endian ? " big" : " little");
    EXPECT_EQ(stats.intensity_clamped, 0U) << int{datatype};
  }
}

TEST(DdsReadPoints, IntensityOfEveryNumericTypeScaledToReflectance) {
  // The default scale per datatype: the full range of an integer type maps to [0, 1].
  check_intensity_type(point_field::kInt8, std::int8_t{127}, 1.0F);
  check_intensity_type(point_field::kUint8, std::uint8_t{255}, 1.0F);
  check_intensity_type(point_field::kUint8, std::uint8_t{51}, 51.0F * (1.0F / 255.0F));
  check_intensity_type(point_field::kInt16, std::int16_t{32767}, 1.0F);
  check_intensity_type(point_field::kUint16, std::uint16_t{65535}, 1.0F);
  check_intensity_type(point_field::kUint16, std::uint16_t{13107}, 13107.0F * (1.0F / 65535.0F));
  check_intensity_type(point_field::kInt32, std::int32_t{2147483647}, 1.0F);
  check_intensity_type(point_field::kUint32, std::uint32_t{4294967295U}, 1.0F);
  check_intensity_type(point_field::kUint32, std::uint32_t{0}, 0.0F);
  check_intensity_type(point_field::kFloat32, 0.375F, 0.375F);
  check_intensity_type(point_field::kFloat64, 0.625, 0.625F);
}

TEST(DdsReadPoints, DefaultScalesAreThoseOfTheTable) {
  EXPECT_EQ(default_intensity_scale(point_field::kUint8), 1.0F / 255.0F);
  EXPECT_EQ(default_intensity_scale(point_field::kUint16), 1.0F / 65535.0F);
  EXPECT_EQ(default_intensity_scale(point_field::kInt8), 1.0F / 127.0F);
  EXPECT_EQ(default_intensity_scale(point_field::kInt16), 1.0F / 32767.0F);
  EXPECT_EQ(default_intensity_scale(point_field::kFloat32), 1.0F);
  EXPECT_EQ(default_intensity_scale(point_field::kFloat64), 1.0F);
  EXPECT_EQ(default_intensity_scale(0), 0.0F);
  EXPECT_EQ(default_intensity_scale(9), 0.0F);
}

TEST(DdsReadPoints, ExplicitScaleReplacesTheDefault) {
  // Velodyne's driver sends a FLOAT32 intensity 0..255: scale 1 / 255.
  check_intensity_type(point_field::kFloat32, 51.0F, 51.0F * (1.0F / 255.0F),
                       {.scale = 1.0F / 255.0F});
  // A UINT16 field that only uses 0..255 (8-bit calibrated reflectivity).
  check_intensity_type(point_field::kUint16, std::uint16_t{102}, 102.0F * (1.0F / 255.0F),
                       {.scale = 1.0F / 255.0F});
  check_intensity_type(point_field::kUint8, std::uint8_t{200}, 200.0F * 0.004F, {.scale = 0.004F});
}

TEST(DdsReadPoints, IntensityOutsideTheUnitRangeIsClampedAndCounted) {
  struct Case {
    float raw;
    float expected;
  };
  for (const Case c : {Case{200.0F, 1.0F}, Case{-3.0F, 0.0F}, Case{1.5F, 1.0F},
                       Case{std::numeric_limits<float>::quiet_NaN(), 0.0F},
                       Case{std::numeric_limits<float>::infinity(), 1.0F},
                       Case{-std::numeric_limits<float>::infinity(), 0.0F}}) {
    ReadStats stats;
    const geometry::Point p = read_one(point_field::kFloat32, c.raw, {}, stats);
    EXPECT_EQ(p.intensity, c.expected) << c.raw;
    EXPECT_EQ(stats.intensity_clamped, 1U) << c.raw;
  }
  ReadStats stats;
  EXPECT_EQ(read_one(point_field::kInt8, std::int8_t{-7}, {}, stats).intensity, 0.0F);
  EXPECT_EQ(stats.intensity_clamped, 1U);
  // Exactly 0 and 1 are inside.
  EXPECT_EQ(read_one(point_field::kFloat32, 1.0F, {}, stats).intensity, 1.0F);
  EXPECT_EQ(stats.intensity_clamped, 0U);
}

TEST(DdsReadPoints, NamedIntensityFieldIsTheOneRead) {
  // Ouster: intensity FLOAT32 (signal photons) and reflectivity UINT16 in one point.
  Sample<PointCloud2Msg> msg;
  set_fields(msg.get(), {{"x", 0, point_field::kFloat32},
                         {"y", 4, point_field::kFloat32},
                         {"z", 8, point_field::kFloat32},
                         {"intensity", 16, point_field::kFloat32},
                         {"reflectivity", 24, point_field::kUint16}});
  msg->point_step = 48;
  msg->width = 1;
  msg->height = 1;
  msg->row_step = 48;
  msg->is_bigendian = testing::host_big_endian();
  set_data_size(msg.get(), 48);
  store_value(msg->data._buffer + 16, 900.0F, msg->is_bigendian);
  store_value(msg->data._buffer + 24, std::uint16_t{6553}, msg->is_bigendian);
  CloudLayout layout;
  geometry::Point p{};
  ReadStats stats;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  EXPECT_EQ(layout.intensity_offset, 16U);
  ASSERT_EQ(read_points(msg.get(), layout, std::span(&p, 1), stats), 1U);
  EXPECT_EQ(p.intensity, 1.0F);  // 900 photons clamp to 1: the wrong field for the model
  EXPECT_EQ(stats.intensity_clamped, 1U);
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout, {.field = "reflectivity"}), CloudFault::none);
  EXPECT_EQ(layout.intensity_offset, 24U);
  EXPECT_EQ(layout.intensity_type, point_field::kUint16);
  ASSERT_EQ(read_points(msg.get(), layout, std::span(&p, 1), stats), 1U);
  EXPECT_EQ(p.intensity, 6553.0F * (1.0F / 65535.0F));
  EXPECT_EQ(stats.intensity_clamped, 0U);
  // A named field that the cloud lacks is a missing intensity.
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout, {.field = "signal"}), CloudFault::none);
  EXPECT_EQ(layout.intensity_type, 0);
  EXPECT_EQ(parse_layout(msg.get(), kCap, layout,
                         {.field = "signal", .missing = MissingIntensity::refuse}),
            CloudFault::missing_intensity);
}

TEST(DdsReadPoints, MissingIntensityIsTheFillValue) {
  auto points = some_points(4);
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  msg->fields._length = 3;
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout, {.fill = 0.25F}), CloudFault::none);
  EXPECT_EQ(layout.intensity_type, 0);
  std::vector<geometry::Point> out(4);
  ReadStats stats;
  ASSERT_EQ(read_points(msg.get(), layout, out, stats), 4U);
  for (const geometry::Point& p : out) {
    EXPECT_EQ(p.intensity, 0.25F);
  }
  EXPECT_EQ(stats.intensity_clamped, 0U);
}

TEST(DdsReadPoints, CheckRefusesUnusableIntensityOptions) {
  EXPECT_EQ(check(IntensityOptions{}), nullptr);
  EXPECT_EQ(check({.scale = 1.0F / 255.0F, .fill = 1.0F}), nullptr);
  EXPECT_NE(check({.scale = -1.0F}), nullptr);
  EXPECT_NE(check({.scale = std::numeric_limits<float>::quiet_NaN()}), nullptr);
  EXPECT_NE(check({.scale = std::numeric_limits<float>::infinity()}), nullptr);
  EXPECT_NE(check({.fill = 1.5F}), nullptr);
  EXPECT_NE(check({.fill = -0.1F}), nullptr);
  EXPECT_NE(check({.fill = std::numeric_limits<float>::quiet_NaN()}), nullptr);
}

TEST(DdsReadPoints, StatsCountWhatDidNotFit) {
  auto points = some_points(10);
  points[2].x = std::numeric_limits<float>::quiet_NaN();
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::vector<geometry::Point> out(4);
  ReadStats stats;
  ASSERT_EQ(read_points(msg.get(), layout, out, stats), 4U);
  EXPECT_EQ(stats.finite, 9U);
  EXPECT_EQ(stats.non_finite, 1U);
  EXPECT_EQ(stats.written, 4U);
  EXPECT_EQ(stats.over_capacity, 5U);
}

TEST(DdsReadPoints, FallbackIntensityNames) {
  for (const char* name : {"i", "reflectivity"}) {
    Sample<PointCloud2Msg> msg;
    make_standard_cloud(msg.get(), some_points(3));
    dds_free(msg->fields._buffer[3].name);
    msg->fields._buffer[3].name = dds_string_dup(name);
    CloudLayout layout;
    ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none) << name;
    EXPECT_EQ(layout.intensity_type, point_field::kFloat32) << name;
  }
}

TEST(DdsReadPoints, NoIntensityReadsZero) {
  auto points = some_points(5);
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  msg->fields._length = 3;
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  EXPECT_EQ(layout.intensity_type, 0);
  std::vector<geometry::Point> out(5);
  std::size_t non_finite = 0;
  ASSERT_EQ(read_points(msg.get(), layout, out, non_finite), 5U);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(out[i].x, points[i].x);
    EXPECT_EQ(out[i].intensity, 0.0F);
  }
}

TEST(DdsReadPoints, SkipsAndCountsNonFinitePoints) {
  auto points = some_points(6);
  points[1].x = std::numeric_limits<float>::quiet_NaN();
  points[3].y = std::numeric_limits<float>::infinity();
  points[4].z = -std::numeric_limits<float>::infinity();
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::vector<geometry::Point> out(6);
  std::size_t non_finite = 0;
  ASSERT_EQ(read_points(msg.get(), layout, out, non_finite), 3U);
  EXPECT_EQ(non_finite, 3U);
  EXPECT_TRUE(same_bits(out[0], points[0]));
  EXPECT_TRUE(same_bits(out[1], points[2]));
  EXPECT_TRUE(same_bits(out[2], points[5]));
}

TEST(DdsReadPoints, TruncatesToTheOutputAndSaysHowManyThereWere) {
  const auto points = some_points(100);
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::vector<geometry::Point> out(30, geometry::Point{-1, -1, -1, -1});
  std::size_t non_finite = 0;
  EXPECT_EQ(read_points(msg.get(), layout, out, non_finite), 100U);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_TRUE(same_bits(out[i], points[i]));
  }
}

TEST(DdsReadPoints, BoxIsHalfOpenLikeThePillarisersGrid) {
  const PointBox box{
      .x_min = 0.0F, .x_max = 10.0F, .y_min = -5.0F, .y_max = 5.0F, .z_min = -3.0F, .z_max = 1.0F};
  const std::vector<geometry::Point> points = {
      {0.0F, -5.0F, -3.0F, 0.1F},                           // every minimum: in
      {std::nextafter(10.0F, 0.0F), 4.999F, 0.999F, 0.2F},  // just below the maxima: in
      {10.0F, 0.0F, 0.0F, 0.3F},                            // x = x_max: out
      {5.0F, 5.0F, 0.0F, 0.4F},                             // y = y_max: out
      {5.0F, 0.0F, 1.0F, 0.5F},                             // z = z_max: out
      {std::nextafter(0.0F, -1.0F), 0.0F, 0.0F, 0.6F},      // just below x_min: out
      {5.0F, 0.0F, -3.5F, 0.7F},                            // below z_min: out
      {5.0F, 0.0F, 0.0F, 0.8F},                             // in
  };
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::vector<geometry::Point> out(8);
  ReadStats stats;
  ASSERT_EQ(read_points(msg.get(), layout, box, out, stats), 3U);
  EXPECT_EQ(stats.finite, 8U);
  EXPECT_EQ(stats.outside, 5U);
  EXPECT_EQ(stats.over_capacity, 0U);
  EXPECT_TRUE(same_bits(out[0], points[0]));
  EXPECT_TRUE(same_bits(out[1], points[1]));
  EXPECT_TRUE(same_bits(out[2], points[7]));
}

// A 128-beam, 260k-point scan that starts behind the vehicle: the first quarter of it (65k
// points) lies outside the grid. A room just larger than the in-grid points holds all of them
// when culled on copy, and loses part of the in-grid sector when copied as the points come.
TEST(DdsReadPoints, DenseCloudKeepsEveryInGridPointWhenCulled) {
  constexpr std::size_t kBeams = 128;
  constexpr std::size_t kColumns = 2032;  // 260,096 points
  const PointBox grid{.x_min = 0.0F,
                      .x_max = 69.12F,
                      .y_min = -39.68F,
                      .y_max = 39.68F,
                      .z_min = -3.0F,
                      .z_max = 1.0F};
  auto inside = [&grid](const geometry::Point& p) {
    return p.x >= grid.x_min && p.x < grid.x_max && p.y >= grid.y_min && p.y < grid.y_max &&
           p.z >= grid.z_min && p.z < grid.z_max;
  };
  std::vector<geometry::Point> points;
  points.reserve(kBeams * kColumns);
  for (std::size_t c = 0; c < kColumns; ++c) {
    // Azimuth from pi (behind) round to 3 pi: the front (x > 0) is the middle of the scan.
    const double a = 3.14159265358979 * (1.0 + 2.0 * static_cast<double>(c) / kColumns);
    for (std::size_t b = 0; b < kBeams; ++b) {
      const double r = 5.0 + 0.3 * static_cast<double>(b);
      points.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                        -1.5F + 0.01F * static_cast<float>(b), 0.5F});
    }
  }
  std::size_t in_grid = 0;
  for (const geometry::Point& p : points) {
    in_grid += inside(p) ? 1 : 0;
  }
  ASSERT_GT(in_grid, 50'000U);
  ASSERT_LT(in_grid, points.size() / 2);
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  const std::size_t room = in_grid + 1000;
  std::vector<geometry::Point> out(room);
  ReadStats stats;
  ASSERT_EQ(read_points(msg.get(), layout, grid, out, stats), in_grid);
  EXPECT_EQ(stats.finite, points.size());
  EXPECT_EQ(stats.outside, points.size() - in_grid);
  EXPECT_EQ(stats.over_capacity, 0U);
  for (std::size_t i = 0; i < in_grid; ++i) {
    ASSERT_TRUE(inside(out[i])) << i;
  }
  // Without culling, the room fills with the points behind the vehicle first.
  ASSERT_EQ(read_points(msg.get(), layout, out, stats), room);
  EXPECT_EQ(stats.over_capacity, points.size() - room);
  std::size_t kept_in_grid = 0;
  for (const geometry::Point& p : out) {
    kept_in_grid += inside(p) ? 1 : 0;
  }
  EXPECT_LT(kept_in_grid + 50'000U, in_grid);
  // Culled into a smaller room: in-grid points beyond it are over capacity, counted apart.
  out.resize(10'000);
  ASSERT_EQ(read_points(msg.get(), layout, grid, out, stats), 10'000U);
  EXPECT_EQ(stats.outside, points.size() - in_grid);
  EXPECT_EQ(stats.over_capacity, in_grid - 10'000U);
}

// The node's frames: a transform applied as points are read, before the box test; the
// identity copies the points bit for bit.
TEST(DdsReadPoints, TransformMovesPointsBeforeTheBoxTest) {
  const std::vector<geometry::Point> points = {
      {1.0F, 2.0F, 3.0F, 0.25F}, {10.0F, -1.0F, 0.5F, 0.5F}, {-4.0F, 0.0F, 1.7F, 0.75F}};
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), points);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  // A quarter turn about z and a lift: (x, y, z) -> (-y + 1, x, z - 1.73).
  PointTransform tf;
  const float r[9] = {0.0F, -1.0F, 0.0F, 1.0F, 0.0F, 0.0F, 0.0F, 0.0F, 1.0F};
  std::copy(std::begin(r), std::end(r), std::begin(tf.r));
  tf.t[0] = 1.0F;
  tf.t[2] = -1.73F;
  tf.identity = false;
  // Moved, the second point lies at y = 10: outside; before the move it was inside.
  const PointBox box{.x_min = -5.0F, .x_max = 5.0F, .y_min = -5.0F, .y_max = 5.0F};
  std::vector<geometry::Point> out(8);
  ReadStats stats;
  ASSERT_EQ(read_points(msg.get(), layout, tf, box, out, stats), 2U);
  EXPECT_EQ(stats.outside, 1U);
  EXPECT_FLOAT_EQ(out[0].x, -1.0F);
  EXPECT_FLOAT_EQ(out[0].y, 1.0F);
  EXPECT_FLOAT_EQ(out[0].z, 3.0F - 1.73F);
  EXPECT_EQ(out[0].intensity, 0.25F);
  EXPECT_FLOAT_EQ(out[1].x, 1.0F);
  EXPECT_FLOAT_EQ(out[1].y, -4.0F);
  // The identity is a plain copy.
  ASSERT_EQ(read_points(msg.get(), layout, PointTransform{}, PointBox{}, out, stats), 3U);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(std::memcmp(&out[i], &points[i], sizeof(geometry::Point)), 0) << i;
  }
}

TEST(DdsReadPoints, EmptyCloudIsFine) {
  Sample<PointCloud2Msg> msg;
  make_standard_cloud(msg.get(), {});
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::size_t non_finite = 0;
  EXPECT_EQ(read_points(msg.get(), layout, {}, non_finite), 0U);
}

TEST(DdsFillCloud, RoundTripsBitForBit) {
  auto points = some_points(1000);
  points[17].intensity = -0.0F;
  points[18].x = std::numeric_limits<float>::denorm_min();
  Sample<PointCloud2Msg> msg;
  ASSERT_TRUE(reserve_point_cloud(msg.get(), 1000));
  const std::uint8_t* data = msg->data._buffer;
  ASSERT_EQ(fill_cloud(points, -1'500'000'000, "lidar_top", msg.get()), 1000U);
  EXPECT_EQ(msg->data._buffer, data);  // filled in place
  EXPECT_STREQ(msg->header.frame_id, "lidar_top");
  EXPECT_EQ(msg->header.stamp.sec, -2);
  EXPECT_EQ(msg->header.stamp.nanosec, 500'000'000U);
  EXPECT_EQ(msg->row_step, 16'000U);
  EXPECT_TRUE(msg->is_dense);
  CloudLayout layout;
  ASSERT_EQ(parse_layout(msg.get(), kCap, layout), CloudFault::none);
  std::vector<geometry::Point> out(1000);
  std::size_t non_finite = 0;
  ASSERT_EQ(read_points(msg.get(), layout, out, non_finite), 1000U);
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(same_bits(out[i], points[i])) << i;
  }
}

TEST(DdsFillCloud, TruncatesToCapacityAndLongFrameIds) {
  const auto points = some_points(50);
  Sample<PointCloud2Msg> msg;
  ASSERT_TRUE(reserve_point_cloud(msg.get(), 20));
  const std::string long_id(100, 'f');
  EXPECT_EQ(fill_cloud(points, 0, long_id.c_str(), msg.get()), 20U);
  EXPECT_EQ(msg->width, 20U);
  EXPECT_EQ(msg->data._length, 320U);
  EXPECT_EQ(std::strlen(msg->header.frame_id), kFrameIdCapacity - 1);
}

TEST(DdsFillCloud, RefusesWhatASequenceCannotHold) {
  Sample<PointCloud2Msg> msg;
  EXPECT_FALSE(reserve_point_cloud(msg.get(), 1U << 28));
}

TEST(DdsFillCloud, UnpreparedMessageGetsNoPoints) {
  const auto points = some_points(5);
  Sample<PointCloud2Msg> msg;  // nothing reserved: nothing may be written
  EXPECT_EQ(fill_cloud(points, 0, "x", msg.get()), 0U);
  EXPECT_EQ(msg->width, 0U);
}

}  // namespace
}  // namespace mixsup::dds
