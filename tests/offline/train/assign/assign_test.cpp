#include "mixsup/train/assign/assign.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"

#include "scene.hpp"

namespace mixsup::train {
namespace {

using testing::add_cluster;
using testing::fill_box;

// 1 m cells over [0, 20) x [0, 20): pixel (r, c) covers x in [c, c + 1), y in [r, r + 1).
AssignConfig unit_config() {
  AssignConfig c;
  c.geometry = {0.0F, 0.0F, 1.0F, 20, 20};
  return c;
}

float at(const Targets& t, const HeadGeometry& g, int row, int col, io::ObjectClass cls) {
  return t.heatmap[(static_cast<std::size_t>(row) * static_cast<std::size_t>(g.cols) +
                    static_cast<std::size_t>(col)) *
                       kNumHeatmapChannels +
                   static_cast<std::size_t>(cls)];
}

std::size_t pixel(const HeadGeometry& g, int row, int col) {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(g.cols) +
         static_cast<std::size_t>(col);
}

TEST(AssignTest, BoxLabelPeakSitsAtItsPointsCentreAndRegressesToTheTrueCentre) {
  const AssignConfig cfg = unit_config();
  Sample s;
  // A car seen from one side only: its points fill the rear 20 % of the box (u in [-0.5, -0.3]
  // of l = 5 m), so their extents' midpoint is x = 10.5 - 2.5 + 0.5 = 8.5, two cells behind the
  // box centre at 10.5.
  const geometry::Box box{10.5F, 10.5F, 0.0F, 5.0F, 2.0F, 1.5F, 0.0F};
  fill_box(s.points, box, 6, -0.5F, -0.3F);
  s.boxes.push_back({io::ObjectClass::car, box});
  const Targets t = assign(s, cfg);
  const geometry::Vec3 centre = box_cluster_centre(s.points, box);
  ASSERT_EQ(static_cast<int>(std::floor(centre.x)), 8);
  EXPECT_EQ(at(t, cfg.geometry, 10, 8, io::ObjectClass::car), 1.0F);
  EXPECT_LT(at(t, cfg.geometry, 10, 10, io::ObjectClass::car), 1.0F);  // not the box centre
  EXPECT_EQ(at(t, cfg.geometry, 10, 8, io::ObjectClass::pedestrian), 0.0F);
  // Regression only at the peak pixel, and its offset reaches the true centre: 2.5 cells.
  for (std::size_t p = 0; p < t.mask.size(); ++p) {
    EXPECT_EQ(t.mask[p], p == pixel(cfg.geometry, 10, 8) ? 1 : 0) << p;
  }
  ASSERT_EQ(t.entries.size(), 1U);
  const RegressionEntry& e = t.entries[0];
  EXPECT_EQ(e.pixel, pixel(cfg.geometry, 10, 8));
  EXPECT_NEAR(e.target[kDx], 2.5, 1e-5);
  EXPECT_GT(e.target[kDx], 1.0F);
  EXPECT_NEAR(e.target[kDy], 0.5, 1e-5);
  EXPECT_FLOAT_EQ(e.target[kZ], 0.0F);
  EXPECT_NEAR(e.target[kLogL], std::log(5.0), 1e-6);
  EXPECT_NEAR(e.target[kLogW], std::log(2.0), 1e-6);
  EXPECT_NEAR(e.target[kLogH], std::log(1.5), 1e-6);
  EXPECT_NEAR(e.target[kSinYaw], 0.0, 1e-7);
  EXPECT_NEAR(e.target[kCosYaw], 1.0, 1e-7);
  // The dense map holds the same target at that pixel.
  for (int c = 0; c < kNumRegressionChannels; ++c) {
    EXPECT_EQ(t.regression[pixel(cfg.geometry, 10, 8) * kNumRegressionChannels +
                           static_cast<std::size_t>(c)],
              e.target[static_cast<std::size_t>(c)]);
  }
  // Decoding the target as the head's decoder will gives back the box centre.
  EXPECT_NEAR(cfg.geometry.x_min + (8 + e.target[kDx]) * cfg.geometry.cell, box.x, 1e-5);
  EXPECT_NEAR(cfg.geometry.y_min + (10 + e.target[kDy]) * cfg.geometry.cell, box.y, 1e-5);
  EXPECT_EQ(t.num_peaks, 1U);
  EXPECT_EQ(t.num_box_labels, 1U);
}

TEST(AssignTest, YawAndHeightTargets) {
  const AssignConfig cfg = unit_config();
  Sample s;
  const geometry::Box box{5.2F, 7.7F, -1.25F, 4.0F, 1.8F, 1.6F, 2.5F};
  fill_box(s.points, box, 4);
  s.boxes.push_back({io::ObjectClass::car, box});
  const Targets t = assign(s, cfg);
  ASSERT_EQ(t.entries.size(), 1U);
  EXPECT_FLOAT_EQ(t.entries[0].target[kZ], -1.25F);
  EXPECT_NEAR(t.entries[0].target[kSinYaw], std::sin(2.5), 1e-6);
  EXPECT_NEAR(t.entries[0].target[kCosYaw], std::cos(2.5), 1e-6);
}

TEST(AssignTest, SizeTargetsAreLogsAgainstTheLabelClassesPrior) {
  AssignConfig cfg = unit_config();
  cfg.size_prior = {{{4.0F, 2.0F, 1.5F}, {0.5F, 0.5F, 2.0F}, {2.0F, 0.5F, 1.0F}}};
  Sample s;
  const geometry::Box car{5.5F, 5.5F, -1.0F, 5.0F, 2.0F, 1.5F, 0.0F};
  const geometry::Box cyclist{14.5F, 14.5F, -1.0F, 1.0F, 0.5F, 2.0F, 0.0F};
  fill_box(s.points, car, 4);
  fill_box(s.points, cyclist, 4);
  s.boxes.push_back({io::ObjectClass::car, car});
  s.boxes.push_back({io::ObjectClass::cyclist, cyclist});
  const Targets t = assign(s, cfg);
  ASSERT_EQ(t.entries.size(), 2U);
  EXPECT_NEAR(t.entries[0].target[kLogL], std::log(5.0 / 4.0), 1e-6);
  EXPECT_NEAR(t.entries[0].target[kLogW], 0.0, 1e-6);
  EXPECT_NEAR(t.entries[0].target[kLogH], 0.0, 1e-6);
  EXPECT_NEAR(t.entries[1].target[kLogL], std::log(0.5), 1e-6);
  EXPECT_NEAR(t.entries[1].target[kLogW], 0.0, 1e-6);
  EXPECT_NEAR(t.entries[1].target[kLogH], std::log(2.0), 1e-6);
}

TEST(AssignTest, RefusesASizePriorThatIsNotPositive) {
  AssignConfig cfg = unit_config();
  validate(cfg);
  cfg.size_prior[2][1] = 0.0F;
  EXPECT_THROW(validate(cfg), AssignError);
  cfg.size_prior[2][1] = std::nanf("");
  EXPECT_THROW(validate(cfg), AssignError);
}

TEST(AssignTest, EmptyBoxPeaksAtTheBoxCentre) {
  const AssignConfig cfg = unit_config();
  Sample s;
  s.points.push_back({1.0F, 1.0F, 0.0F, 0.0F});  // far from the box
  const geometry::Box box{12.5F, 4.5F, 0.0F, 4.0F, 2.0F, 1.5F, 0.3F};
  s.boxes.push_back({io::ObjectClass::car, box});
  const Targets t = assign(s, cfg);
  EXPECT_EQ(at(t, cfg.geometry, 4, 12, io::ObjectClass::car), 1.0F);
  ASSERT_EQ(t.entries.size(), 1U);
  EXPECT_NEAR(t.entries[0].target[kDx], 0.5, 1e-6);
}

TEST(AssignTest, ClusterPeaksAtItsCentreWithTheMinRadiusAndNoRegression) {
  AssignConfig cfg = unit_config();
  Sample s;
  const geometry::Box truth{6.0F, 3.0F, 0.0F, 0.6F, 0.6F, 1.7F, 0.0F};
  const SampleCluster& c =
      add_cluster(s, io::ObjectClass::pedestrian, fill_box(s.points, truth, 3));
  const int row = static_cast<int>(std::floor(c.centre.y));
  const int col = static_cast<int>(std::floor(c.centre.x));
  const Targets t = assign(s, cfg);
  EXPECT_EQ(at(t, cfg.geometry, row, col, io::ObjectClass::pedestrian), 1.0F);
  // Radius 2 (pedestrian): sigma = 5 / 6; the window ends 2 pixels out.
  const double sigma = 5.0 / 6.0;
  EXPECT_NEAR(at(t, cfg.geometry, row, col + 1, io::ObjectClass::pedestrian),
              std::exp(-1.0 / (2.0 * sigma * sigma)), 1e-7);
  EXPECT_NEAR(at(t, cfg.geometry, row + 2, col + 2, io::ObjectClass::pedestrian),
              std::exp(-8.0 / (2.0 * sigma * sigma)), 1e-7);
  EXPECT_GT(at(t, cfg.geometry, row, col + 2, io::ObjectClass::pedestrian), 0.0F);
  EXPECT_EQ(at(t, cfg.geometry, row, col + 3, io::ObjectClass::pedestrian), 0.0F);
  EXPECT_EQ(at(t, cfg.geometry, row + 3, col, io::ObjectClass::pedestrian), 0.0F);
  EXPECT_TRUE(t.entries.empty());
  for (const std::uint8_t m : t.mask) {
    EXPECT_EQ(m, 0);
  }
  for (const float v : t.regression) {
    EXPECT_EQ(v, 0.0F);
  }
  EXPECT_EQ(t.num_peaks, 1U);
  EXPECT_EQ(t.num_box_labels, 0U);

  // The min radius is the configured one: 5 reaches 5 pixels.
  cfg.min_radius[static_cast<std::size_t>(io::ObjectClass::pedestrian)] = 5;
  const Targets t5 = assign(s, cfg);
  EXPECT_GT(at(t5, cfg.geometry, row, col + 5, io::ObjectClass::pedestrian), 0.0F);
  EXPECT_EQ(at(t5, cfg.geometry, row, col + 6, io::ObjectClass::pedestrian), 0.0F);
}

TEST(AssignTest, CarClusterUsesRadiusThreeEvenWhenItsBoxWouldGetMore) {
  // A large car cluster at 0.1 m cells: a box of its size would get radius 12 (next test), the
  // cluster gets exactly min_radius 3.
  AssignConfig cfg;
  cfg.geometry = {0.0F, 0.0F, 0.1F, 100, 100};
  Sample s;
  SampleCluster c;
  c.cls = io::ObjectClass::car;
  c.centre = {5.05F, 5.05F, 0.0F};  // pixel (50, 50)
  c.radius = 2.5F;
  s.clusters.push_back(c);
  const Targets t = assign(s, cfg);
  EXPECT_EQ(at(t, cfg.geometry, 50, 50, io::ObjectClass::car), 1.0F);
  EXPECT_GT(at(t, cfg.geometry, 50, 53, io::ObjectClass::car), 0.0F);
  EXPECT_EQ(at(t, cfg.geometry, 50, 54, io::ObjectClass::car), 0.0F);
}

TEST(AssignTest, BoxRadiusIsCornerNetsTruncatedOrTheMinimum) {
  // Hand computation for a 45 x 20 cell box and overlap 0.1: r1 = (65 + sqrt(65^2 - 4 * 736.36))
  // / 2 = 50.39; r2 = (130 + sqrt(130^2 - 16 * 810)) / 2 = 96.38; r3 = (-13 + sqrt(13^2 + 1.6 *
  // 810)) / 2 = 12.64. The minimum is r3, truncated to 12.
  EXPECT_NEAR(gaussian_radius(45.0, 20.0, 0.1), 12.637, 1e-3);
  EXPECT_NEAR(gaussian_radius(20.0, 45.0, 0.1), 12.637, 1e-3);  // symmetric
  AssignConfig cfg;
  cfg.geometry = {0.0F, 0.0F, 0.1F, 100, 100};
  EXPECT_EQ(box_radius(cfg, io::ObjectClass::car, 4.5F, 2.0F), 12);
  // A car at the default 0.64 m cells: 6.25 x 3.125 cells give r3 = 1.875 -> 1 < 3.
  const AssignConfig def;
  EXPECT_NEAR(gaussian_radius(4.0 / 0.64, 2.0 / 0.64, 0.1), 1.875, 1e-3);
  EXPECT_EQ(box_radius(def, io::ObjectClass::car, 4.0F, 2.0F), 3);
  EXPECT_EQ(box_radius(def, io::ObjectClass::pedestrian, 0.8F, 0.6F), 2);

  // The drawn window follows: radius 12 reaches 12 pixels, not 13.
  Sample s;
  const geometry::Box box{5.05F, 5.05F, 0.0F, 4.5F, 2.0F, 1.5F, 0.0F};
  s.boxes.push_back({io::ObjectClass::car, box});  // no point: peak at the box centre
  const Targets t = assign(s, cfg);
  EXPECT_EQ(at(t, cfg.geometry, 50, 50, io::ObjectClass::car), 1.0F);
  EXPECT_GT(at(t, cfg.geometry, 50, 62, io::ObjectClass::car), 0.0F);
  EXPECT_EQ(at(t, cfg.geometry, 50, 63, io::ObjectClass::car), 0.0F);
}

TEST(AssignTest, OverlappingGaussiansTakeTheMaximum) {
  const AssignConfig cfg = unit_config();
  std::vector<float> map(static_cast<std::size_t>(20 * 20 * 3), 0.0F);
  draw_gaussian(map, 20, 20, 3, 0, {10, 10}, 2);
  draw_gaussian(map, 20, 20, 3, 0, {10, 12}, 2);
  const double sigma = 5.0 / 6.0;
  const auto g = [&](double d2) { return std::exp(-d2 / (2.0 * sigma * sigma)); };
  EXPECT_EQ(map[(10 * 20 + 10) * 3], 1.0F);
  EXPECT_EQ(map[(10 * 20 + 12) * 3], 1.0F);
  EXPECT_NEAR(map[(10 * 20 + 11) * 3], g(1.0), 1e-7);  // max, not the sum 2 g(1)
  EXPECT_NEAR(map[(11 * 20 + 11) * 3], g(2.0), 1e-7);
  EXPECT_NEAR(map[(10 * 20 + 9) * 3], g(1.0), 1e-7);
  EXPECT_THROW(draw_gaussian(map, 20, 20, 3, 3, {0, 0}, 1), AssignError);
  EXPECT_THROW(draw_gaussian(map, 20, 21, 3, 0, {0, 0}, 1), AssignError);
  (void)cfg;
}

TEST(AssignTest, ObjectsOutsideTheMapAreSkippedAndNotCounted) {
  const AssignConfig cfg = unit_config();
  Sample s;
  SampleCluster out;
  out.cls = io::ObjectClass::cyclist;
  out.centre = {-0.5F, 5.0F, 0.0F};  // CenterPoint's truncation would put this in column 0
  out.radius = 1.0F;
  s.clusters.push_back(out);
  SampleCluster beyond = out;
  beyond.centre = {5.0F, 20.0F, 0.0F};  // y = 20 is the first row past the map
  s.clusters.push_back(beyond);
  const geometry::Box box{25.0F, 5.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  fill_box(s.points, box, 3);
  s.boxes.push_back({io::ObjectClass::car, box});
  // Inside: a box near the edge whose Gaussian is clipped.
  const geometry::Box edge{19.5F, 0.5F, 0.0F, 1.0F, 1.0F, 1.5F, 0.0F};
  s.boxes.push_back({io::ObjectClass::car, edge});
  const Targets t = assign(s, cfg);
  EXPECT_EQ(t.skipped_clusters, 2U);
  EXPECT_EQ(t.skipped_boxes, 1U);
  EXPECT_EQ(t.num_peaks, 1U);
  EXPECT_EQ(t.num_box_labels, 1U);
  ASSERT_EQ(t.entries.size(), 1U);
  EXPECT_EQ(t.entries[0].pixel, pixel(cfg.geometry, 0, 19));
  float sum = 0.0F;
  for (int r = 0; r < 20; ++r) {
    for (int c = 0; c < 20; ++c) {
      sum += at(t, cfg.geometry, r, c, io::ObjectClass::cyclist);
    }
  }
  EXPECT_EQ(sum, 0.0F);
}

TEST(AssignTest, FullSupervisionCountsEveryObjectAsAPeakAndABox) {
  const AssignConfig cfg = unit_config();
  Sample s;
  for (int i = 0; i < 4; ++i) {
    const geometry::Box b{2.5F + 4.0F * static_cast<float>(i), 10.0F, 0.0F, 3.0F, 1.5F, 1.5F,
                          0.1F * static_cast<float>(i)};
    fill_box(s.points, b, 3);
    s.boxes.push_back({static_cast<io::ObjectClass>(i % 3), b});
  }
  const Targets t = assign(s, cfg);
  EXPECT_EQ(t.num_peaks, 4U);
  EXPECT_EQ(t.num_box_labels, 4U);
  EXPECT_EQ(t.entries.size(), 4U);
  int masked = 0;
  for (const std::uint8_t m : t.mask) {
    masked += m;
  }
  EXPECT_EQ(masked, 4);
}

TEST(AssignTest, ReusedTargetsAreReset) {
  const AssignConfig cfg = unit_config();
  Sample a;
  const geometry::Box b{5.5F, 5.5F, 0.0F, 3.0F, 1.5F, 1.5F, 0.0F};
  fill_box(a.points, b, 3);
  a.boxes.push_back({io::ObjectClass::car, b});
  Targets t;
  assign(a, cfg, t);
  ASSERT_EQ(t.num_peaks, 1U);
  const Sample empty;
  assign(empty, cfg, t);
  EXPECT_EQ(t.num_peaks, 0U);
  EXPECT_TRUE(t.entries.empty());
  for (const float v : t.heatmap) {
    ASSERT_EQ(v, 0.0F);
  }
}

TEST(AssignTest, RefusesBadConfigAndBoxes) {
  AssignConfig cfg = unit_config();
  const Sample s;
  cfg.geometry.cell = 0.0F;
  EXPECT_THROW((void)assign(s, cfg), AssignError);
  cfg = unit_config();
  cfg.min_overlap = 1.0;
  EXPECT_THROW((void)assign(s, cfg), AssignError);
  cfg = unit_config();
  cfg.min_radius[1] = -1;
  EXPECT_THROW((void)assign(s, cfg), AssignError);
  Sample bad;
  bad.boxes.push_back({io::ObjectClass::car, {1.0F, 1.0F, 0.0F, 0.0F, 1.0F, 1.0F, 0.0F}});
  EXPECT_THROW((void)assign(bad, unit_config()), AssignError);
}

TEST(AssignTest, BoxClusterCentreMatchesABruteForceScan) {
  labels::Rng rng(17);
  std::vector<geometry::Point> pts;
  for (int i = 0; i < 4000; ++i) {
    pts.push_back({static_cast<float>(labels::uniform(rng, -30.0, 30.0)),
                   static_cast<float>(labels::uniform(rng, -20.0, 20.0)),
                   static_cast<float>(labels::uniform(rng, -2.0, 1.0)), 0.0F});
  }
  int non_empty = 0;
  for (int k = 0; k < 60; ++k) {
    // Some boxes reach past the points' extent, some lie wholly outside it.
    const geometry::Box box{static_cast<float>(labels::uniform(rng, -40.0, 40.0)),
                            static_cast<float>(labels::uniform(rng, -25.0, 25.0)),
                            static_cast<float>(labels::uniform(rng, -1.5, 0.5)),
                            static_cast<float>(labels::uniform(rng, 0.5, 8.0)),
                            static_cast<float>(labels::uniform(rng, 0.5, 3.0)),
                            static_cast<float>(labels::uniform(rng, 0.5, 2.0)),
                            static_cast<float>(labels::uniform(rng, -3.14, 3.14))};
    std::vector<std::uint8_t> mask(pts.size());
    std::size_t count = 0;
    ASSERT_EQ(geometry::points_in_box(pts, box, geometry::Region::box3d, 0.0F, mask, &count),
              geometry::Status::ok);
    geometry::Vec3 want{box.x, box.y, box.z};
    if (count > 0) {
      ++non_empty;
      float lo[3] = {1e30F, 1e30F, 1e30F};
      float hi[3] = {-1e30F, -1e30F, -1e30F};
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (mask[i] != 0) {
          const float v[3] = {pts[i].x, pts[i].y, pts[i].z};
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
          }
        }
      }
      const auto mid = [&](int a) { return static_cast<float>(0.5 * (double{lo[a]} + hi[a])); };
      want = {mid(0), mid(1), mid(2)};
    }
    const geometry::Vec3 got = box_cluster_centre(pts, box);
    EXPECT_EQ(got.x, want.x) << k;
    EXPECT_EQ(got.y, want.y) << k;
    EXPECT_EQ(got.z, want.z) << k;
  }
  EXPECT_GT(non_empty, 20);
  EXPECT_LT(non_empty, 60);
}

TEST(AssignTest, PixelOfUsesFloor) {
  const HeadGeometry g{0.0F, -25.6F, 0.64F, 80, 80};
  EXPECT_FALSE(pixel_of(g, -0.01, 0.0).has_value());
  EXPECT_FALSE(pixel_of(g, 51.2, 0.0).has_value());
  EXPECT_FALSE(pixel_of(g, 1.0, std::nan("")).has_value());
  const auto p = pixel_of(g, 0.65, -25.6 + 0.64 * 3.5);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->col, 1);
  EXPECT_EQ(p->row, 3);
}

}  // namespace
}  // namespace mixsup::train
