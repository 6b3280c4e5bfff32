#include "mixsup/detectors/pillarize.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "small_config.hpp"

namespace mixsup::detectors {
namespace {

using geometry::Point;

struct Buffers {
  explicit Buffers(const Config& c) {
    const PillarBufferSizes s = pillar_buffer_sizes(c);
    features.resize(s.features);
    pillar_of_point.resize(s.pillar_of_point);
    coords.resize(s.coords);
    cells.resize(s.cell_to_pillar);
    sums.resize(s.pillar_sums);
    reset_cells(cells);
  }
  PillarBuffers view() { return {features, pillar_of_point, coords, cells, sums}; }
  std::vector<float> features;
  std::vector<std::int32_t> pillar_of_point;
  std::vector<nn::BevCoord> coords;
  std::vector<std::int32_t> cells;
  std::vector<float> sums;
};

TEST(Pillarize, AssignsPillarsAndDecoratesWithMeanAndCentreOffsets) {
  const Config c = testing::small_config();
  Buffers b(c);
  // Two points in pillar (row 20, col 3): x in [0.96, 1.28), y in [0, 0.32); one in (row 0, col 0).
  const std::vector<Point> pts = {
      {1.00F, 0.10F, -1.0F, 0.5F}, {1.20F, 0.30F, -0.5F, 0.25F}, {0.1F, -6.3F, 0.0F, 1.0F}};
  const PillarStats s = pillarize(c, pts, b.view(), /*batch=*/2, /*pillar_base=*/5);
  EXPECT_EQ(s.points_in, 3);
  EXPECT_EQ(s.points_kept, 3);
  EXPECT_EQ(s.pillars, 2);
  EXPECT_EQ(b.coords[0].batch, 2);
  EXPECT_EQ(b.coords[0].y, 20);
  EXPECT_EQ(b.coords[0].x, 3);
  EXPECT_EQ(b.coords[1].y, 0);
  EXPECT_EQ(b.coords[1].x, 0);
  EXPECT_EQ(b.pillar_of_point[0], 5);
  EXPECT_EQ(b.pillar_of_point[1], 5);
  EXPECT_EQ(b.pillar_of_point[2], 6);
  const float* f = b.features.data();
  EXPECT_FLOAT_EQ(f[0], 1.0F);
  EXPECT_FLOAT_EQ(f[3], 0.5F);
  EXPECT_NEAR(f[4], 1.00F - 1.10F, 1e-6);  // x - mean x
  EXPECT_NEAR(f[5], 0.10F - 0.20F, 1e-6);
  EXPECT_NEAR(f[6], -1.0F - -0.75F, 1e-6);
  EXPECT_NEAR(f[7], 1.00F - 1.12F, 1e-6);  // x - pillar centre x (3.5 * 0.32)
  EXPECT_NEAR(f[8], 0.10F - 0.16F, 1e-6);  // y - (-6.4 + 20.5 * 0.32)
  const float* g = f + 2 * kPointFeatures;
  EXPECT_FLOAT_EQ(g[4], 0.0F);  // alone in its pillar
  EXPECT_NEAR(g[7], 0.1F - 0.16F, 1e-6);
  EXPECT_TRUE(std::all_of(b.cells.begin(), b.cells.end(), [](std::int32_t v) { return v == -1; }))
      << "the cell map must be left all -1 for the next frame";
}

TEST(Pillarize, WithoutAbsoluteXyTheFirstTwoFeaturesAreZeroAndTheRestUnchanged) {
  Config c = testing::small_config();
  const std::vector<Point> pts = {
      {1.00F, 0.10F, -1.0F, 0.5F}, {1.20F, 0.30F, -0.5F, 0.25F}, {0.1F, -6.3F, 0.0F, 1.0F}};
  Buffers with(c);
  (void)pillarize(c, pts, with.view(), 0, 0);
  c.point_features.absolute_xy = false;
  Buffers without(c);
  const PillarStats s = pillarize(c, pts, without.view(), 0, 0);
  ASSERT_EQ(s.points_kept, 3);
  const auto row = static_cast<std::size_t>(kPointFeatures);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float* a = with.features.data() + i * row;
    const float* b = without.features.data() + i * row;
    EXPECT_EQ(b[0], 0.0F);
    EXPECT_EQ(b[1], 0.0F);
    EXPECT_NE(a[0], 0.0F);
    for (std::size_t k = 2; k < row; ++k) {
      EXPECT_EQ(a[k], b[k]) << "point " << i << " feature " << k;
    }
  }
}

TEST(Pillarize, CountsEveryRejectionByReason) {
  const Config c = testing::small_config();
  Buffers b(c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Point> pts = {
      {nan, 0, 0, 0},
      {1, inf, 0, 0},
      {1, 1, 1, nan},  // non-finite, intensity included
      {-0.01F, 0, 0, 0},
      {12.8F, 0, 0, 0},
      {1, 6.4F, 0, 0},
      {1, 0, 1.0F, 0},
      {1, 0, -3.01F, 0},
      {1e30F, 0, 0, 0},           // out of range
      {12.79F, 6.39F, 0.99F, 0},  // inside, in the last cell
  };
  const PillarStats s = pillarize(c, pts, b.view());
  EXPECT_EQ(s.rejected_non_finite, 3);
  EXPECT_EQ(s.rejected_out_of_range, 6);
  EXPECT_EQ(s.points_kept, 1);
  EXPECT_EQ(b.coords[0].x, 39);
  EXPECT_EQ(b.coords[0].y, 39);
}

TEST(Pillarize, TruncatesAtPointAndPillarCapacity) {
  Config c = testing::small_config();
  c.capacity = {.max_points = 5, .max_pillars = 2};
  Buffers b(c);
  std::vector<Point> pts;
  for (int i = 0; i < 4; ++i) {  // 4 points, each in its own pillar along x
    pts.push_back({0.1F + 0.32F * static_cast<float>(i), 0.0F, 0.0F, 0.0F});
  }
  for (int i = 0; i < 4; ++i) {  // 4 more in the first pillar
    pts.push_back({0.1F, 0.01F * static_cast<float>(i), 0.0F, 0.0F});
  }
  const PillarStats s = pillarize(c, pts, b.view());
  EXPECT_EQ(s.pillars, 2);
  EXPECT_EQ(s.dropped_pillar_capacity, 2);  // points 2 and 3 opened pillars 3 and 4
  EXPECT_EQ(s.points_kept, 5);              // 2 + the first 3 of the 4 extra
  EXPECT_EQ(s.dropped_point_capacity, 1);
  EXPECT_EQ(s.points_kept + s.dropped_pillar_capacity + s.dropped_point_capacity, s.points_in);
}

TEST(Pillarize, ShortBuffersDropEverythingAndWriteNothing) {
  const Config c = testing::small_config();
  Buffers b(c);
  PillarBuffers v = b.view();
  v.coords = v.coords.first(v.coords.size() - 1);
  const std::vector<Point> pts = {{1, 1, 0, 0}};
  const PillarStats s = pillarize(c, pts, v);
  EXPECT_EQ(s.points_kept, 0);
  EXPECT_EQ(s.dropped_point_capacity, 1);
}

TEST(Pillarize, EveryPointInOnePillarIsOnePillar) {
  Config c = testing::small_config();
  c.capacity.max_points = 1000;
  Buffers b(c);
  const std::vector<Point> pts(1000, Point{5.0F, 1.0F, 0.0F, 0.5F});
  const PillarStats s = pillarize(c, pts, b.view());
  EXPECT_EQ(s.pillars, 1);
  EXPECT_EQ(s.points_kept, 1000);
  EXPECT_NEAR(b.features[4], 0.0F, 1e-5);  // the mean is the point itself
}

}  // namespace
}  // namespace mixsup::detectors
