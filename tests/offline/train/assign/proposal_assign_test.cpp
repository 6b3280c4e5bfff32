// The second stage's assignment (docs/method.md section 4): rotated 3D box-cluster IoU against
// hand counts, the soft ramp, every assignment case, seeded sampling, and the score loss's
// gradient by finite differences.

#include "mixsup/train/assign/proposal_assign.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"
#include "mixsup/train/assign/refine_loss.hpp"

namespace mixsup::train {
namespace {

geometry::Box proposal_box(float x, float y, float z, float l, float w, float h, float yaw) {
  return {x, y, z, l, w, h, yaw};
}

TEST(BoxClusterIou3d, CountsThePointsOfTheRotatedBoxByHand) {
  // A 2 m cube at the origin: 4 points inside, one beside it, one above it.
  const std::vector<geometry::Point> points = {
      {0.0F, 0.0F, 0.0F, 0.0F},   {0.5F, 0.5F, 0.5F, 0.0F}, {-0.5F, 0.0F, 0.9F, 0.0F},
      {0.9F, -0.9F, -0.9F, 0.0F}, {2.0F, 0.0F, 0.0F, 0.0F}, {0.0F, 0.0F, 1.5F, 0.0F}};
  const geometry::Box cube = proposal_box(0, 0, 0, 2, 2, 2, 0);
  // C = {0, 1, 4, 5}: 2 of them inside; |P(R)| = 4, |C| = 4: 2 / (4 + 4 - 2).
  const std::vector<std::uint32_t> cluster = {0, 1, 4, 5};
  EXPECT_FLOAT_EQ(box_cluster_iou_3d(points, cube, cluster), 2.0F / 6.0F);
  // All four inside points: 1. The two outside ones: 0 (the one above fails the height test).
  EXPECT_FLOAT_EQ(box_cluster_iou_3d(points, cube, std::vector<std::uint32_t>{0, 1, 2, 3}), 1.0F);
  EXPECT_FLOAT_EQ(box_cluster_iou_3d(points, cube, std::vector<std::uint32_t>{4, 5}), 0.0F);
  // Turned by 45 degrees, 4 m long and 1 m wide: (1, 1) lies on its axis, (1, -1) across it.
  const std::vector<geometry::Point> turned = {
      {1.0F, 1.0F, 0.0F, 0.0F}, {1.0F, -1.0F, 0.0F, 0.0F}, {-1.2F, -1.2F, 0.0F, 0.0F}};
  const geometry::Box diagonal = proposal_box(0, 0, 0, 4, 1, 2, 0.78539816F);
  // P(R) = {0, 2}; C = {0, 1}: 1 / (2 + 2 - 1).
  EXPECT_FLOAT_EQ(box_cluster_iou_3d(turned, diagonal, std::vector<std::uint32_t>{0, 1}),
                  1.0F / 3.0F);
  EXPECT_FLOAT_EQ(box_cluster_iou_3d({}, diagonal, {}), 0.0F);
}

TEST(SoftTarget, RampsFromZeroAtAQuarterToOneAtThreeQuarters) {
  EXPECT_EQ(soft_target(0.1F, 0.25F, 0.75F), 0.0F);
  EXPECT_EQ(soft_target(0.25F, 0.25F, 0.75F), 0.0F);
  EXPECT_FLOAT_EQ(soft_target(0.5F, 0.25F, 0.75F), 0.5F);
  EXPECT_FLOAT_EQ(soft_target(0.6F, 0.25F, 0.75F), 0.7F);
  EXPECT_EQ(soft_target(0.75F, 0.25F, 0.75F), 1.0F);
  EXPECT_EQ(soft_target(0.9F, 0.25F, 0.75F), 1.0F);
}

detectors::Detection proposal(geometry::Box box, io::ObjectClass cls) {
  return {.box = box, .cls = static_cast<std::int32_t>(cls), .score = 0.5F};
}

// A car box label at x = 10, a car cluster of 6 points at x = 30, a second car cluster of 6
// points at x = 13 (inside a shifted proposal over the box, outside the box itself).
Sample proposal_scene() {
  Sample s;
  s.frame_id = "scene";
  s.boxes.push_back({io::ObjectClass::car, proposal_box(10, 0, 0, 4, 2, 2, 0)});
  for (const float x : {29.5F, 29.8F, 30.0F, 30.2F, 30.4F, 30.6F}) {
    s.points.push_back({x, 0.2F, 0.1F, 0.3F});
  }
  for (const float x : {12.8F, 12.9F, 13.0F, 13.1F, 13.2F, 13.3F}) {
    s.points.push_back({x, -0.1F, 0.0F, 0.3F});
  }
  for (std::uint32_t base : {0U, 6U}) {
    SampleCluster c;
    c.cls = io::ObjectClass::car;
    for (std::uint32_t i = 0; i < 6; ++i) {
      c.point_ids.push_back(base + i);
    }
    c.centre = {base == 0 ? 30.05F : 13.05F, 0.0F, 0.0F};
    c.radius = 0.8F;
    s.clusters.push_back(c);
  }
  return s;
}

TEST(AssignProposals, EachCase) {
  const Sample s = proposal_scene();
  const ProposalAssignConfig c;
  const std::vector<detectors::Detection> proposals = {
      // 0: the box itself: box-matched, regression, full score.
      proposal(proposal_box(10, 0, 0, 4, 2, 2, 0), io::ObjectClass::car),
      // 1: shifted 1.5 m: 3D IoU 2.5 / 5.5 with the box and no cluster point inside.
      proposal(proposal_box(8.5F, 0, 0, 4, 2, 2, 0), io::ObjectClass::car),
      // 2: over the far cluster: 6 of 6 points, nothing else inside: cluster IoU 1.
      proposal(proposal_box(30, 0, 0, 4, 2, 2, 0), io::ObjectClass::car),
      // 3: shifted 1.5 m the other way, over the near cluster: box IoU 2.5 / 5.5, cluster 1.
      proposal(proposal_box(11.5F, 0, 0, 4, 2, 2, 0), io::ObjectClass::car),
      // 4: a pedestrian on the car box: other classes' labels are not its own.
      proposal(proposal_box(10, 0, 0, 4, 2, 2, 0), io::ObjectClass::pedestrian),
      // 5: nowhere near anything.
      proposal(proposal_box(45, 10, 0, 4, 2, 2, 0), io::ObjectClass::car),
      // 6: over part of the far cluster: x in [27.9, 30.1] holds 3 of its 6 points and
      //    nothing else: 3 / (3 + 6 - 3).
      proposal(proposal_box(29.0F, 0, 0, 2.2F, 2, 2, 0), io::ObjectClass::car),
  };
  const std::vector<ProposalTarget> t = assign_proposals(s, proposals, c);
  ASSERT_EQ(t.size(), proposals.size());

  EXPECT_NEAR(t[0].box_iou, 1.0F, 1e-5F);
  EXPECT_EQ(t[0].match, ProposalMatch::box);
  EXPECT_TRUE(t[0].regress);
  EXPECT_EQ(t[0].box, 0);
  EXPECT_EQ(t[0].score, 1.0F);
  for (const float r : t[0].residuals) {
    EXPECT_NEAR(r, 0.0F, 1e-5F);
  }

  EXPECT_NEAR(t[1].box_iou, 2.5F / 5.5F, 1e-5F);
  EXPECT_EQ(t[1].cluster_iou, 0.0F);
  EXPECT_EQ(t[1].match, ProposalMatch::box);
  EXPECT_FALSE(t[1].regress) << "box IoU 0.45 is below 0.55";
  EXPECT_NEAR(t[1].score, (2.5F / 5.5F - 0.25F) / 0.5F, 1e-5F);

  EXPECT_EQ(t[2].box_iou, 0.0F);
  EXPECT_FLOAT_EQ(t[2].cluster_iou, 1.0F);
  EXPECT_EQ(t[2].match, ProposalMatch::cluster);
  EXPECT_FALSE(t[2].regress) << "clusters give score targets only";
  EXPECT_EQ(t[2].score, 1.0F);

  EXPECT_NEAR(t[3].box_iou, 2.5F / 5.5F, 1e-5F);
  EXPECT_FLOAT_EQ(t[3].cluster_iou, 1.0F);
  EXPECT_FLOAT_EQ(t[3].iou, 1.0F) << "the larger of the two";
  EXPECT_EQ(t[3].match, ProposalMatch::cluster);
  EXPECT_FALSE(t[3].regress);
  EXPECT_EQ(t[3].score, 1.0F);

  EXPECT_EQ(t[4].iou, 0.0F);
  EXPECT_EQ(t[4].match, ProposalMatch::none);
  EXPECT_EQ(t[4].score, 0.0F);
  EXPECT_FALSE(t[4].regress);

  EXPECT_EQ(t[5].iou, 0.0F);
  EXPECT_EQ(t[5].score, 0.0F);

  EXPECT_FLOAT_EQ(t[6].cluster_iou, 0.5F);
  EXPECT_NEAR(t[6].score, 0.5F, 1e-6F);
  EXPECT_FALSE(t[6].regress);

  ProposalAssignConfig bad = c;
  bad.soft_low = 0.8F;
  EXPECT_THROW((void)assign_proposals(s, proposals, bad), AssignError);
}

std::vector<ProposalTarget> targets_with(std::size_t fg, std::size_t bg) {
  std::vector<ProposalTarget> t(fg + bg);
  for (std::size_t i = 0; i < fg; ++i) {
    t[i * (fg + bg) / fg].iou = 0.8F;
  }
  return t;
}

std::size_t foreground(const std::vector<ProposalTarget>& t, const std::vector<std::uint32_t>& p) {
  return static_cast<std::size_t>(
      std::count_if(p.begin(), p.end(), [&](std::uint32_t i) { return t[i].iou >= 0.55F; }));
}

TEST(SampleProposals, HalfForegroundSeededAndToppedUp) {
  ProposalAssignConfig c;
  c.samples = 4;
  const std::vector<ProposalTarget> t = targets_with(3, 7);
  const std::vector<std::uint32_t> a = sample_proposals(t, c, 5);
  ASSERT_EQ(a.size(), 4U);
  EXPECT_EQ(foreground(t, a), 2U);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(sample_proposals(t, c, 5), a) << "same seed, same proposals";
  bool differs = false;
  for (std::uint64_t seed = 6; seed < 16 && !differs; ++seed) {
    differs = sample_proposals(t, c, seed) != a;
  }
  EXPECT_TRUE(differs) << "the seed picks";
  // Too little background: foreground fills the rest.
  const std::vector<ProposalTarget> few_bg = targets_with(3, 1);
  EXPECT_EQ(foreground(few_bg, sample_proposals(few_bg, c, 1)), 3U);
  EXPECT_EQ(sample_proposals(few_bg, c, 1).size(), 4U);
  // Fewer proposals than samples: all of them.
  c.samples = 64;
  EXPECT_EQ(sample_proposals(t, c, 1).size(), t.size());
}

TEST(SoftScoreLoss, ValueAndFiniteDifferenceGradient) {
  const std::vector<float> x0 = {0.0F, 0.0F};
  const std::vector<float> t0 = {1.0F, 0.5F};
  // softplus(0) = log 2 each; - t x = 0.
  EXPECT_NEAR(soft_score_loss(x0, t0, 2.0, {}), std::log(2.0), 1e-12);
  EXPECT_TRUE(std::isfinite(
      soft_score_loss(std::vector<float>{90.0F, -90.0F}, std::vector<float>{0.0F, 1.0F}, 1.0, {})));
  labels::Rng rng(7);
  std::vector<float> x(40);
  std::vector<float> t(40);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = static_cast<float>(labels::uniform(rng, -5.0, 5.0));
    t[i] = static_cast<float>(labels::uniform01(rng));
  }
  std::vector<float> grad(x.size());
  (void)soft_score_loss(x, t, 9.0, grad);
  double max_err = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::vector<float> up = x;
    std::vector<float> down = x;
    up[i] += 1e-2F;
    down[i] -= 1e-2F;
    const double h = static_cast<double>(up[i]) - static_cast<double>(down[i]);
    const double fd = (soft_score_loss(up, t, 9.0, {}) - soft_score_loss(down, t, 9.0, {})) / h;
    max_err = std::max(max_err, std::abs(fd - static_cast<double>(grad[i])));
  }
  EXPECT_LT(max_err, 1e-4);
  EXPECT_THROW((void)soft_score_loss(x, std::vector<float>(3), 1.0, {}), AssignError);
}

}  // namespace
}  // namespace mixsup::train
