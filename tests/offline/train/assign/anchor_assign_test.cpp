// anchor-pillar's assignment: SECOND's box matching and MixSup's box-cluster IoU, on hand-built
// frames and against brute-force counts.

#include "mixsup/train/assign/anchor_assign.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {
namespace {

using detectors::anchor_box;
using detectors::kAnchorsPerCell;

// 12.8 m x 12.8 m, head 20 x 20 cells of 0.64 m.
AnchorAssignConfig small_anchor_assign() {
  AnchorAssignConfig c;
  c.model.architecture = detectors::Architecture::anchor_pillar;
  c.model.backbone.direction_bins = 2;
  c.model.grid = {.x_min = 0.0F,
                  .x_max = 12.8F,
                  .y_min = -6.4F,
                  .y_max = 6.4F,
                  .z_min = -3.0F,
                  .z_max = 1.0F,
                  .pillar = 0.32F};
  return c;
}

std::size_t anchor_at(const AnchorAssignConfig& c, int row, int col, int a) {
  return static_cast<std::size_t>((row * c.model.head_width() + col) * kAnchorsPerCell + a);
}

SampleBox box_label(io::ObjectClass cls, const geometry::Box& b) {
  return {.cls = cls, .box = b};
}

// n x n points evenly over [x0, x1) x [y0, y1) at height z; their ids.
std::vector<std::uint32_t> grid_points(Sample& s, float x0, float x1, float y0, float y1, int n,
                                       float z = -1.0F) {
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      ids.push_back(static_cast<std::uint32_t>(s.points.size()));
      s.points.push_back({x0 + (x1 - x0) * (static_cast<float>(i) + 0.5F) / static_cast<float>(n),
                          y0 + (y1 - y0) * (static_cast<float>(j) + 0.5F) / static_cast<float>(n),
                          z, 0.5F});
    }
  }
  return ids;
}

SampleCluster cluster_of(io::ObjectClass cls, std::vector<std::uint32_t> ids) {
  SampleCluster c;
  c.cls = cls;
  c.point_ids = std::move(ids);
  return c;
}

TEST(AnchorAssign, ABoxOnAnAnchorIsItsPositiveWithZeroResiduals) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  const geometry::Box car = anchor_box(c.model, 10, 8, 0);
  s.boxes.push_back(box_label(io::ObjectClass::car, car));
  const AnchorTargets t = assign_anchors(s, c);
  const std::size_t i = anchor_at(c, 10, 8, 0);
  EXPECT_EQ(t.labels[i], AnchorLabel::positive);
  EXPECT_FLOAT_EQ(t.box_iou[i], 1.0F);
  // The turned car anchor of that cell: 1.6^2 / (2 * 3.9 * 1.6 - 1.6^2) = 0.258 < 0.45.
  EXPECT_NEAR(t.box_iou[i + 1], 2.56 / (12.48 - 2.56), 1e-5);
  EXPECT_EQ(t.labels[i + 1], AnchorLabel::negative);
  // Pedestrian and cyclist anchors never meet a car box.
  for (int a = 2; a < kAnchorsPerCell; ++a) {
    EXPECT_EQ(t.box_iou[anchor_at(c, 10, 8, a)], 0.0F);
    EXPECT_EQ(t.labels[anchor_at(c, 10, 8, a)], AnchorLabel::negative);
  }
  ASSERT_GE(t.entries.size(), 1U);
  bool found = false;
  for (const AnchorRegressionEntry& e : t.entries) {
    if (e.anchor == i) {
      found = true;
      for (const float v : e.target) {
        EXPECT_NEAR(v, 0.0F, 1e-6F);
      }
      EXPECT_EQ(e.direction, detectors::direction_bin(0.0F));
    }
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(t.box_positives, t.entries.size());
  EXPECT_EQ(t.positives, t.entries.size());
  EXPECT_EQ(t.cluster_positives, 0U);
  std::size_t ignored = 0;
  for (const AnchorLabel l : t.labels) {
    ignored += l == AnchorLabel::ignore ? 1U : 0U;
  }
  EXPECT_EQ(t.negatives + t.positives + ignored, t.labels.size());
}

TEST(AnchorAssign, LabelsFollowTheThresholdsOfABruteForceNearestIou) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  s.boxes.push_back(
      box_label(io::ObjectClass::car,
                {.x = 5.1F, .y = 0.7F, .z = -0.9F, .l = 4.2F, .w = 1.7F, .h = 1.5F, .yaw = 0.2F}));
  s.boxes.push_back(box_label(
      io::ObjectClass::pedestrian,
      {.x = 9.6F, .y = -3.2F, .z = -0.9F, .l = 0.7F, .w = 0.65F, .h = 1.7F, .yaw = 0.05F}));
  s.boxes.push_back(box_label(
      io::ObjectClass::cyclist,
      {.x = 2.2F, .y = -4.0F, .z = -0.9F, .l = 1.8F, .w = 0.6F, .h = 1.7F, .yaw = -0.9F}));
  const AnchorTargets t = assign_anchors(s, c);
  std::size_t ignored = 0;
  std::size_t forced = 0;
  for (int row = 0; row < c.model.head_height(); ++row) {
    for (int col = 0; col < c.model.head_width(); ++col) {
      for (int a = 0; a < kAnchorsPerCell; ++a) {
        const std::size_t i = anchor_at(c, row, col, a);
        const auto k = static_cast<std::size_t>(detectors::anchor_class(a));
        float best = 0.0F;
        for (const SampleBox& b : s.boxes) {
          if (static_cast<std::size_t>(b.cls) == k) {
            best =
                std::max(best, geometry::iou_bev_nearest(anchor_box(c.model, row, col, a), b.box));
          }
        }
        ASSERT_FLOAT_EQ(t.box_iou[i], best);
        if (best >= c.matched[k]) {
          EXPECT_EQ(t.labels[i], AnchorLabel::positive);
        } else if (t.labels[i] == AnchorLabel::positive) {
          ++forced;  // a box's best anchor below the matched threshold
        } else if (best >= c.unmatched[k]) {
          EXPECT_EQ(t.labels[i], AnchorLabel::ignore);
          ++ignored;
        } else {
          EXPECT_EQ(t.labels[i], AnchorLabel::negative);
        }
      }
    }
  }
  EXPECT_GT(ignored, 0U) << "the scene must exercise the band between the thresholds";
  EXPECT_GE(forced, 1U)
      << "the pedestrian between four cells has its best anchor below 0.35, still positive";
  // Every box has at least one positive anchor of its class.
  for (const SampleBox& b : s.boxes) {
    bool has = false;
    for (const AnchorRegressionEntry& e : t.entries) {
      has = has || e.cls == b.cls;
    }
    EXPECT_TRUE(has);
  }
}

TEST(AnchorAssign, ResidualsDecodeToTheBoxAndTheDirectionIsItsBin) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  const geometry::Box car{
      .x = 6.0F, .y = 1.0F, .z = -1.0F, .l = 4.0F, .w = 1.7F, .h = 1.5F, .yaw = -2.0F};
  s.boxes.push_back(box_label(io::ObjectClass::car, car));
  const AnchorTargets t = assign_anchors(s, c);
  ASSERT_FALSE(t.entries.empty());
  for (const AnchorRegressionEntry& e : t.entries) {
    const auto cell = static_cast<std::int32_t>(e.anchor) / kAnchorsPerCell;
    const geometry::Box anchor =
        anchor_box(c.model, cell / c.model.head_width(), cell % c.model.head_width(),
                   static_cast<std::int32_t>(e.anchor) % kAnchorsPerCell);
    const geometry::Box back = detectors::decode_residuals(anchor, e.target);
    EXPECT_NEAR(back.x, car.x, 1e-5F);
    EXPECT_NEAR(back.y, car.y, 1e-5F);
    EXPECT_NEAR(back.l, car.l, 1e-5F);
    EXPECT_NEAR(std::cos(back.yaw - car.yaw), 1.0F, 1e-5F);
    EXPECT_EQ(e.direction, 1) << "-2 rad lies in [-3 pi / 4, pi / 4), bin 1";
  }
}

TEST(AnchorAssign, AClusterFillingAnAnchorMakesItPositiveForClassificationOnly) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  const geometry::Box a = anchor_box(c.model, 9, 9, 0);
  s.clusters.push_back(cluster_of(
      io::ObjectClass::car, grid_points(s, a.x - 1.9F, a.x + 1.9F, a.y - 0.75F, a.y + 0.75F, 10)));
  const AnchorTargets t = assign_anchors(s, c);
  const std::size_t i = anchor_at(c, 9, 9, 0);
  EXPECT_FLOAT_EQ(t.cluster_iou[i], 1.0F);
  EXPECT_EQ(t.labels[i], AnchorLabel::positive);
  EXPECT_GE(t.cluster_positives, 1U);
  EXPECT_EQ(t.positives, t.cluster_positives);
  EXPECT_TRUE(t.entries.empty()) << "no regression from a cluster";
  EXPECT_EQ(t.box_positives, 0U);
  EXPECT_EQ(t.unmatched_clusters, 0U);
  // Far from the cluster, nothing changes; a pedestrian anchor under it is not the car's.
  EXPECT_EQ(t.labels[anchor_at(c, 1, 1, 0)], AnchorLabel::negative);
  EXPECT_EQ(t.cluster_iou[anchor_at(c, 9, 9, 2)], 0.0F);
}

TEST(AnchorAssign, PartlyOutsideClustersGroundPointsAndEmptyAnchors) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  const geometry::Box a = anchor_box(c.model, 9, 9, 0);  // 3.9 x 1.6
  // 100 cluster points, half of them beyond the anchor's front edge (x + 1.95).
  std::vector<std::uint32_t> ids =
      grid_points(s, a.x + 0.05F, a.x + 1.85F, a.y - 0.7F, a.y + 0.7F, 5);
  const std::vector<std::uint32_t> outside =
      grid_points(s, a.x + 2.05F, a.x + 3.85F, a.y - 0.7F, a.y + 0.7F, 5);
  ids.insert(ids.end(), outside.begin(), outside.end());
  // 25 ground points under the anchor's back half: in P(R), not in the cluster.
  (void)grid_points(s, a.x - 1.85F, a.x - 0.05F, a.y - 0.7F, a.y + 0.7F, 5, -1.73F);
  s.clusters.push_back(cluster_of(io::ObjectClass::car, ids));
  const AnchorTargets t = assign_anchors(s, c);
  // |P(R) n C| = 25, |P(R)| = 50, |C| = 50: 25 / 75.
  EXPECT_NEAR(t.cluster_iou[anchor_at(c, 9, 9, 0)], 25.0 / 75.0, 1e-6);
  EXPECT_EQ(t.labels[anchor_at(c, 9, 9, 0)], AnchorLabel::ignore) << "0.1 <= 1/3 < 0.8";
  // An anchor over none of the cluster's points (empty or only ground) is the box result's.
  EXPECT_EQ(t.cluster_iou[anchor_at(c, 9, 2, 0)], 0.0F);
  EXPECT_EQ(t.labels[anchor_at(c, 9, 2, 0)], AnchorLabel::negative);
  // The anchor three cells further forward covers the whole cluster and none of the ground.
  EXPECT_FLOAT_EQ(t.cluster_iou[anchor_at(c, 9, 12, 0)], 1.0F);
  EXPECT_EQ(t.labels[anchor_at(c, 9, 12, 0)], AnchorLabel::positive);
  EXPECT_EQ(t.unmatched_clusters, 0U);
}

TEST(AnchorAssign, ClusterThresholdsPerClassAndTheOverrideOfBoxResults) {
  AnchorAssignConfig c = small_anchor_assign();
  const geometry::Box ped = anchor_box(c.model, 5, 5, 2);  // 0.8 x 0.6
  const auto iou_with_ground = [&](int ground_points, io::ObjectClass cls, bool with_box) {
    Sample s;
    // 4 x 4 = 16 cluster points inside the anchor, ground points spread inside it too.
    const std::vector<std::uint32_t> ids =
        grid_points(s, ped.x - 0.35F, ped.x + 0.35F, ped.y - 0.25F, ped.y + 0.25F, 4);
    for (int g = 0; g < ground_points; ++g) {
      s.points.push_back(
          {ped.x - 0.3F + 0.6F * static_cast<float>(g) / static_cast<float>(ground_points),
           ped.y + 0.27F, -1.73F, 0.1F});
    }
    s.clusters.push_back(cluster_of(cls, ids));
    if (with_box) {
      s.boxes.push_back(box_label(io::ObjectClass::pedestrian, ped));
    }
    return assign_anchors(s, c);
  };
  const std::size_t i = anchor_at(c, 5, 5, 2);
  // 16 / (16 + g): g = 10 -> 0.615 (positive at 0.6), g = 12 -> 0.571 (ignored), g = 100 ->
  // 0.138 (below 0.15: no say).
  AnchorTargets t = iou_with_ground(10, io::ObjectClass::pedestrian, false);
  EXPECT_NEAR(t.cluster_iou[i], 16.0 / 26.0, 1e-6);
  EXPECT_EQ(t.labels[i], AnchorLabel::positive);
  t = iou_with_ground(12, io::ObjectClass::pedestrian, false);
  EXPECT_EQ(t.labels[i], AnchorLabel::ignore);
  t = iou_with_ground(100, io::ObjectClass::pedestrian, false);
  EXPECT_NEAR(t.cluster_iou[i], 16.0 / 116.0, 1e-6);
  EXPECT_EQ(t.labels[i], AnchorLabel::negative);
  // For a car cluster the same 0.615 is only "ignored" (car: 0.8 / 0.1): class thresholds.
  const geometry::Box car = anchor_box(c.model, 5, 5, 0);
  {
    Sample s;
    const std::vector<std::uint32_t> ids =
        grid_points(s, car.x - 1.9F, car.x + 1.9F, car.y - 0.75F, car.y + 0.75F, 4);
    for (int g = 0; g < 10; ++g) {
      s.points.push_back({car.x + 0.1F * static_cast<float>(g), car.y + 0.78F, -1.73F, 0.1F});
    }
    s.clusters.push_back(cluster_of(io::ObjectClass::car, ids));
    const AnchorTargets tc = assign_anchors(s, c);
    EXPECT_NEAR(tc.cluster_iou[anchor_at(c, 5, 5, 0)], 16.0 / 26.0, 1e-6);
    EXPECT_EQ(tc.labels[anchor_at(c, 5, 5, 0)], AnchorLabel::ignore);
  }
  // A box-positive anchor a cluster makes "ignored" is ignored for classification but keeps its
  // regression; below the cluster's lower threshold the box result stands.
  t = iou_with_ground(12, io::ObjectClass::pedestrian, true);
  EXPECT_EQ(t.labels[i], AnchorLabel::ignore);
  bool regressed = false;
  for (const AnchorRegressionEntry& e : t.entries) {
    regressed = regressed || e.anchor == i;
  }
  EXPECT_TRUE(regressed);
  EXPECT_EQ(t.box_positives, t.entries.size());
  EXPECT_LT(t.positives, t.box_positives + 1U);
  t = iou_with_ground(100, io::ObjectClass::pedestrian, true);
  EXPECT_EQ(t.labels[i], AnchorLabel::positive);
  EXPECT_EQ(t.cluster_positives, 0U);
}

TEST(AnchorAssign, BoxClusterIouEqualsBruteForceCountsOnARandomFrame) {
  const AnchorAssignConfig c = small_anchor_assign();
  Sample s;
  labels::Rng rng(17);
  for (int i = 0; i < 3000; ++i) {  // some beyond the grid too
    s.points.push_back({static_cast<float>(labels::uniform(rng, -1.0, 14.0)),
                        static_cast<float>(labels::uniform(rng, -7.5, 7.5)),
                        static_cast<float>(labels::uniform(rng, -2.0, 0.5)), 0.3F});
  }
  for (int k = 0; k < 6; ++k) {  // clusters: the points of random discs, two per class
    const double cx = labels::uniform(rng, 1.0, 11.0);
    const double cy = labels::uniform(rng, -5.0, 5.0);
    const double r = labels::uniform(rng, 0.4, 2.0);
    std::vector<std::uint32_t> ids;
    for (std::uint32_t i = 0; i < s.points.size(); ++i) {
      if (std::hypot(s.points[i].x - cx, s.points[i].y - cy) < r) {
        ids.push_back(i);
      }
    }
    s.clusters.push_back(cluster_of(static_cast<io::ObjectClass>(k % 3), ids));
  }
  const AnchorTargets t = assign_anchors(s, c);
  std::size_t touched = 0;
  for (int row = 0; row < c.model.head_height(); ++row) {
    for (int col = 0; col < c.model.head_width(); ++col) {
      for (int a = 0; a < kAnchorsPerCell; ++a) {
        const geometry::Box b = anchor_box(c.model, row, col, a);
        const bool turned = a % 2 == 1;
        const float hx = 0.5F * (turned ? b.w : b.l);
        const float hy = 0.5F * (turned ? b.l : b.w);
        const auto inside = [&](const geometry::Point& p) {
          return p.x >= b.x - hx && p.x < b.x + hx && p.y >= b.y - hy && p.y < b.y + hy;
        };
        std::size_t in_rect = 0;
        for (const geometry::Point& p : s.points) {
          in_rect += inside(p) ? 1U : 0U;
        }
        double best = 0.0;
        for (const SampleCluster& cl : s.clusters) {
          if (static_cast<int>(cl.cls) != detectors::anchor_class(a)) {
            continue;
          }
          std::size_t inter = 0;
          for (const std::uint32_t id : cl.point_ids) {
            inter += inside(s.points[id]) ? 1U : 0U;
          }
          if (inter > 0) {
            best = std::max(best, static_cast<double>(inter) /
                                      static_cast<double>(in_rect + cl.point_ids.size() - inter));
          }
        }
        touched += best > 0.0 ? 1U : 0U;
        ASSERT_NEAR(t.cluster_iou[anchor_at(c, row, col, a)], best, 1e-6)
            << row << " " << col << " " << a;
      }
    }
  }
  EXPECT_GT(touched, 100U);
}

TEST(AnchorAssign, RefusesBadThresholdsAndBoxes) {
  AnchorAssignConfig c = small_anchor_assign();
  c.unmatched[0] = 0.7F;
  EXPECT_THROW(validate(c), AssignError);
  c = small_anchor_assign();
  c.cluster_negative[1] = 0.0F;
  EXPECT_THROW(validate(c), AssignError);
  c = small_anchor_assign();
  c.cluster_positive[2] = 1.5F;
  EXPECT_THROW(validate(c), AssignError);
  c = small_anchor_assign();
  Sample s;
  s.boxes.push_back(
      box_label(io::ObjectClass::car, {.x = 1, .y = 1, .z = 0, .l = -1, .w = 1, .h = 1, .yaw = 0}));
  EXPECT_THROW((void)assign_anchors(s, c), AssignError);
}

}  // namespace
}  // namespace mixsup::train
