// The second stage's forward pieces: RoI pooling against a direct loop (grid samples by the
// bilinear formula at every lattice point, points by testing every point against every box),
// the even subsample under the point cap, the refined detections, the refine graph's shape.

#include "mixsup/detectors/refine.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/anchors.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/nn/aligned_buffer.hpp"

namespace mixsup::detectors {
namespace {

Config refine_test_config() {
  Config c;
  c.grid = {.x_min = 0.0F,
            .x_max = 12.8F,
            .y_min = -6.4F,
            .y_max = 6.4F,
            .z_min = -3.0F,
            .z_max = 1.0F,
            .pillar = 0.32F};
  c.backbone.head_channels = 3;
  c.decode.post_max = 8;
  c.refine = {.enabled = true,
              .proposals = 4,
              .grid = 3,
              .max_points = 256,
              .point_channels = 4,
              .hidden = 8,
              .region_scale = 1.2F};
  return c;
}

struct RoiStorage {
  explicit RoiStorage(const Config& c) : sizes(roi_buffer_sizes(c, 0)) {
    grid = nn::AlignedBuffer(sizes.grid);
    points = nn::AlignedBuffer(sizes.points);
    proposals.resize(sizes.proposals);
    point_roi.resize(sizes.point_roi);
    counts.resize(sizes.counts);
    seen.resize(sizes.seen);
    mask.assign(sizes.cell_mask, 0);
  }
  RoiBuffers buffers() {
    return {proposals, grid.span(), points.span(), point_roi, counts, seen, mask, {}};
  }
  RoiBufferSizes sizes;
  nn::AlignedBuffer grid, points;
  std::vector<Detection> proposals;
  std::vector<std::int32_t> point_roi, counts, seen;
  std::vector<std::uint64_t> mask;
};

// The value of channel ch at world (x, y) by the textbook formula: the four pixel centres
// around it, weights by distance, zero outside the map.
float direct_bilinear(const Config& c, const std::vector<float>& map, float x, float y, int ch) {
  const int h = c.head_height();
  const int w = c.head_width();
  const int channels = c.backbone.head_channels;
  const float cell = c.head_cell();
  float sum = 0.0F;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const float cx = c.grid.x_min + (static_cast<float>(col) + 0.5F) * cell;
      const float cy = c.grid.y_min + (static_cast<float>(row) + 0.5F) * cell;
      const float wx = 1.0F - std::abs(x - cx) / cell;
      const float wy = 1.0F - std::abs(y - cy) / cell;
      if (wx > 0.0F && wy > 0.0F) {
        sum += wx * wy * map[static_cast<std::size_t>((row * w + col) * channels + ch)];
      }
    }
  }
  return sum;
}

std::vector<geometry::Point> random_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> ux(-0.5F, 13.0F), uy(-6.5F, 6.5F), uz(-2.5F, 0.5F),
      ui(0.0F, 1.0F);
  std::vector<geometry::Point> p(n);
  for (auto& q : p) {
    q = {ux(rng), uy(rng), uz(rng), ui(rng)};
  }
  return p;
}

std::vector<float> rows_of(const std::vector<geometry::Point>& points) {
  std::vector<float> rows;
  for (const auto& p : points) {  // the pillariser's layout: x y z i and 5 decorations
    rows.insert(rows.end(), {p.x, p.y, p.z, p.intensity, 9.0F, 9.0F, 9.0F, 9.0F, 9.0F});
  }
  return rows;
}

TEST(PoolRois, MatchesADirectLoop) {
  const Config c = refine_test_config();
  const int h = c.head_height();
  const int w = c.head_width();
  std::vector<float> map(static_cast<std::size_t>(h * w * c.backbone.head_channels));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  for (float& v : map) {
    v = u(rng);
  }
  nn::AlignedBuffer aligned(map.size());
  std::copy(map.begin(), map.end(), aligned.span().begin());
  nn::ConstTensor bev;
  ASSERT_EQ(nn::make_view(std::as_const(aligned).span(), {1, h, w, c.backbone.head_channels}, bev),
            nn::Status::ok);
  const std::vector<Detection> proposals = {
      {.box = {4.0F, 1.0F, -1.0F, 3.9F, 1.6F, 1.5F, 0.3F}, .cls = 0, .score = 0.9F},
      {.box = {8.0F, -3.0F, -1.2F, 0.8F, 0.6F, 1.7F, -2.0F}, .cls = 1, .score = 0.6F},
      {.box = {12.5F, 6.0F, -1.0F, 3.0F, 2.0F, 1.5F, 1.2F}, .cls = 0, .score = 0.3F},  // edge
  };
  const std::vector<geometry::Point> points = random_points(1500, 11);
  const std::vector<float> rows = rows_of(points);
  RoiStorage s(c);
  const RoiPoolResult r = pool_rois(c, bev, proposals, rows, kPointFeatures, s.buffers());
  ASSERT_EQ(r.status, nn::Status::ok);
  ASSERT_EQ(r.proposals, 3);

  const int g = c.refine.grid;
  const auto channels = static_cast<std::size_t>(c.backbone.head_channels);
  std::size_t expected_rows = 0;
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    const geometry::Box region = roi_region(c, proposals[i].box);
    EXPECT_FLOAT_EQ(region.l, proposals[i].box.l * 1.2F);
    for (int a = 0; a < g; ++a) {
      for (int b = 0; b < g; ++b) {
        const float lu = ((static_cast<float>(a) + 0.5F) / static_cast<float>(g) - 0.5F) * region.l;
        const float lv = ((static_cast<float>(b) + 0.5F) / static_cast<float>(g) - 0.5F) * region.w;
        const float x = region.x + lu * std::cos(region.yaw) - lv * std::sin(region.yaw);
        const float y = region.y + lu * std::sin(region.yaw) + lv * std::cos(region.yaw);
        for (std::size_t ch = 0; ch < channels; ++ch) {
          const float got = s.grid.span()[i * roi_grid_features(c) +
                                          static_cast<std::size_t>(a * g + b) * channels + ch];
          EXPECT_NEAR(got, direct_bilinear(c, map, x, y, static_cast<int>(ch)), 1e-5F)
              << "roi " << i << " lattice " << a << "," << b << " channel " << ch;
        }
      }
    }
    // The points: every point against the region, in point order.
    std::vector<geometry::Point> inside;
    for (const auto& p : points) {
      if (geometry::point_in_box(p, region, geometry::Region::box3d)) {
        inside.push_back(p);
      }
    }
    ASSERT_LE(inside.size(), static_cast<std::size_t>(c.refine.max_points))
        << "no subsampling here";
    EXPECT_EQ(s.counts[i], static_cast<std::int32_t>(inside.size()));
    std::size_t k = 0;
    for (std::int32_t row = 0; row < r.points; ++row) {
      if (s.point_roi[static_cast<std::size_t>(row)] != static_cast<std::int32_t>(i)) {
        continue;
      }
      ASSERT_LT(k, inside.size());
      const geometry::Point& p = inside[k++];
      const float dx = p.x - region.x;
      const float dy = p.y - region.y;
      const float pu = dx * std::cos(region.yaw) + dy * std::sin(region.yaw);
      const float pv = -dx * std::sin(region.yaw) + dy * std::cos(region.yaw);
      const float* f = s.points.span().data() + static_cast<std::size_t>(row) * kRoiPointFeatures;
      EXPECT_NEAR(f[0], pu, 1e-5F);
      EXPECT_NEAR(f[1], pv, 1e-5F);
      EXPECT_NEAR(f[2], p.z - region.z, 1e-6F);
      EXPECT_NEAR(f[3], pu / region.l, 1e-6F);
      EXPECT_NEAR(f[4], pv / region.w, 1e-6F);
      EXPECT_NEAR(f[5], (p.z - region.z) / region.h, 1e-6F);
      EXPECT_EQ(f[6], p.intensity);
    }
    EXPECT_EQ(k, inside.size()) << "roi " << i;
    expected_rows += inside.size();
  }
  EXPECT_EQ(static_cast<std::size_t>(r.points), expected_rows);
  EXPECT_GT(expected_rows, 10U) << "the regions held points";
  for (const std::uint64_t word : s.mask) {
    ASSERT_EQ(word, 0U) << "the cell mask is left as found";
  }
}

TEST(PoolRois, CapsThePointsOfARegionWithAnEvenSubsample) {
  Config c = refine_test_config();
  c.refine.max_points = 5;
  nn::AlignedBuffer map(static_cast<std::size_t>(c.head_height() * c.head_width() * 3));
  nn::ConstTensor bev;
  ASSERT_EQ(nn::make_view(std::as_const(map).span(), {1, c.head_height(), c.head_width(), 3}, bev),
            nn::Status::ok);
  // 20 points in a row along a box's axis: every fourth is kept.
  std::vector<geometry::Point> points;
  for (int i = 0; i < 20; ++i) {
    points.push_back({4.0F + 0.1F * static_cast<float>(i), 0.0F, -1.0F, static_cast<float>(i)});
  }
  const std::vector<Detection> proposals = {
      {.box = {5.0F, 0.0F, -1.0F, 3.0F, 1.0F, 1.0F, 0.0F}, .cls = 0, .score = 0.5F}};
  RoiStorage s(c);
  const RoiPoolResult r =
      pool_rois(c, bev, proposals, rows_of(points), kPointFeatures, s.buffers());
  ASSERT_EQ(r.status, nn::Status::ok);
  EXPECT_EQ(s.counts[0], 20);
  ASSERT_EQ(r.points, 5);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(s.points.span()[static_cast<std::size_t>(k) * kRoiPointFeatures + 6],
              static_cast<float>(4 * k + 3));
  }
  // Too many proposals, a wrong map: refused, not read out of bounds.
  const std::vector<Detection> many(5, proposals[0]);
  EXPECT_EQ(pool_rois(c, bev, many, rows_of(points), kPointFeatures, s.buffers()).status,
            nn::Status::invalid_argument);
}

TEST(RefineDetections, DecodesResidualsAndRanksByTheGeometricMeanOfTheScores) {
  const std::vector<Detection> proposals = {
      {.box = {4.0F, 1.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.3F}, .cls = 0, .score = 0.25F},
      {.box = {8.0F, -3.0F, -1.0F, 0.8F, 0.6F, 1.7F, 0.0F}, .cls = 2, .score = 0.81F}};
  const std::vector<float> logits = {0.0F, std::log(0.81F / 0.19F)};
  std::vector<float> residuals(14, 0.0F);
  residuals[0] = 0.1F;  // dx / diagonal of the first
  std::vector<Detection> out(2);
  ASSERT_EQ(refine_detections(proposals, logits, residuals, out), 2U);
  EXPECT_EQ(out[0].cls, 2);
  EXPECT_NEAR(out[0].score, 0.81F, 1e-5F);
  EXPECT_NEAR(out[1].score, std::sqrt(0.25F * 0.5F), 1e-6F);
  EXPECT_NEAR(out[1].box.x, 4.0F + 0.1F * std::sqrt(20.0F), 1e-5F);
  EXPECT_NEAR(out[1].box.l, 4.0F, 1e-5F);
}

TEST(RefineGraph, TakesTheGridAndThePointsAndGivesAScoreAndSevenResiduals) {
  const Config c = refine_test_config();
  const nn::Graph g = build_refine_graph(c);
  ASSERT_EQ(g.input_ids().size(), 2U);
  EXPECT_EQ(g.nodes()[static_cast<std::size_t>(g.input_ids()[0])].channels,
            static_cast<std::ptrdiff_t>(roi_grid_features(c)));
  EXPECT_EQ(g.nodes()[static_cast<std::size_t>(g.input_ids()[1])].channels, kRoiPointFeatures);
  const std::vector<int> outs = g.outputs();
  ASSERT_EQ(outs.size(), 2U);
  EXPECT_EQ(g.nodes()[static_cast<std::size_t>(outs[0])].channels, 1);
  EXPECT_EQ(g.nodes()[static_cast<std::size_t>(outs[1])].channels, kAnchorResiduals);
  Config off = c;
  off.refine.enabled = false;
  EXPECT_THROW((void)build_refine_graph(off), std::invalid_argument);
  Config bad = c;
  bad.refine.proposals = 9;  // above decode.post_max
  EXPECT_FALSE(validate(bad).empty());
}

}  // namespace
}  // namespace mixsup::detectors
