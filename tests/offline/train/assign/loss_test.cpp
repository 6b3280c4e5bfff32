#include "mixsup/train/assign/loss.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/error.hpp"

#include "scene.hpp"

namespace mixsup::train {
namespace {

using testing::add_cluster;
using testing::fill_box;

std::vector<float> random_values(std::size_t n, double lo, double hi, std::uint64_t seed) {
  labels::Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) {
    x = static_cast<float>(labels::uniform(rng, lo, hi));
  }
  return v;
}

// Central differences over every input, with the step measured on the float values actually
// used (x + h is rounded to float), so the check is limited by the loss's double arithmetic only.
template <class Loss>
void expect_gradient(std::vector<float> x, const std::vector<float>& grad, Loss loss,
                     double tolerance) {
  ASSERT_EQ(x.size(), grad.size());
  double max_err = 0.0;
  double max_g = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const float x0 = x[i];
    const float hi = x0 + 1e-3F;
    const float lo = x0 - 1e-3F;
    x[i] = hi;
    const double f_hi = loss(x);
    x[i] = lo;
    const double f_lo = loss(x);
    x[i] = x0;
    const double numeric = (f_hi - f_lo) / (static_cast<double>(hi) - static_cast<double>(lo));
    max_err = std::max(max_err, std::fabs(numeric - grad[i]));
    max_g = std::max(max_g, std::fabs(numeric));
  }
  EXPECT_GT(max_g, 0.0);
  EXPECT_LE(max_err, tolerance * max_g) << "max abs error " << max_err << " of max " << max_g;
}

struct Scene {
  AssignConfig cfg;
  Sample sample;
  Targets targets;
};

// 2 boxes and 3 clusters on a 12 x 10 map of 1 m cells.
Scene make_loss_scene() {
  Scene s;
  s.cfg.geometry = {0.0F, 0.0F, 1.0F, 12, 10};
  const geometry::Box a{2.5F, 3.5F, 0.0F, 3.0F, 1.5F, 1.5F, 0.2F};
  const geometry::Box b{7.5F, 8.5F, 0.0F, 0.8F, 0.6F, 1.7F, -1.0F};
  fill_box(s.sample.points, a, 3);
  fill_box(s.sample.points, b, 3);
  s.sample.boxes.push_back({io::ObjectClass::car, a});
  s.sample.boxes.push_back({io::ObjectClass::pedestrian, b});
  for (int i = 0; i < 3; ++i) {
    const geometry::Box c{1.5F + 3.0F * static_cast<float>(i), 10.0F, 0.0F, 1.0F, 0.6F, 1.5F, 0.0F};
    add_cluster(s.sample, static_cast<io::ObjectClass>(2 - i), fill_box(s.sample.points, c, 2));
  }
  s.targets = assign(s.sample, s.cfg);
  return s;
}

TEST(FocalLossTest, ValueAtHandPickedPixels) {
  const FocalLossConfig cfg;
  const std::vector<float> x = {0.0F, 0.0F, 2.0F};
  const std::vector<float> g = {1.0F, 0.5F, 0.0F};
  const double p2 = 1.0 / (1.0 + std::exp(-2.0));
  // Positive at p = 0.5: 0.25 log 2. Negative at p = 0.5, g = 0.5: 0.5^4 0.25 log 2.
  // Negative at g = 0, p = sigmoid(2): p^2 (-log(1 - p)).
  const double expected =
      0.25 * std::log(2.0) + 0.0625 * 0.25 * std::log(2.0) + p2 * p2 * -std::log(1.0 - p2);
  EXPECT_NEAR(focal_loss(x, g, 1.0, cfg, {}), expected, 1e-12);
  EXPECT_NEAR(focal_loss(x, g, 4.0, cfg, {}), expected / 4.0, 1e-12);
  EXPECT_NEAR(focal_loss(x, g, 0.0, cfg, {}), expected, 1e-12);  // max(1, 0)
}

TEST(FocalLossTest, StableAtSaturatedLogits) {
  const FocalLossConfig cfg;
  const std::vector<float> x = {-80.0F, 80.0F, 80.0F, -80.0F};
  const std::vector<float> g = {1.0F, 0.0F, 1.0F, 0.0F};
  std::vector<float> grad(4);
  const double loss = focal_loss(x, g, 1.0, cfg, grad);
  EXPECT_TRUE(std::isfinite(loss));
  EXPECT_NEAR(loss, 2.0 * 80.0, 1e-6);  // -log sigmoid(-80) twice, the others ~0
  EXPECT_NEAR(grad[0], -1.0, 1e-6);     // a missed peak keeps pulling
  EXPECT_NEAR(grad[1], 1.0, 1e-6);      // a confident false positive too
  EXPECT_NEAR(grad[2], 0.0, 1e-12);
  EXPECT_NEAR(grad[3], 0.0, 1e-12);

  // CenterPoint's clamp: the loss is capped at -log 1e-4 and the gradient vanishes.
  FocalLossConfig clamp;
  clamp.clamp = true;
  const double capped = focal_loss(x, g, 1.0, clamp, grad);
  EXPECT_NEAR(
      capped,
      2.0 * std::pow(1.0 - 1e-4, 2.0) * -std::log(1e-4) + 2.0 * 1e-8 * -std::log(1.0 - 1e-4), 1e-9);
  for (const float v : grad) {
    EXPECT_EQ(v, 0.0F);
  }
}

TEST(FocalLossTest, GradientMatchesFiniteDifferences) {
  const Scene s = make_loss_scene();
  for (const bool clamp : {false, true}) {
    FocalLossConfig cfg;
    cfg.clamp = clamp;
    // |x| <= 5 keeps p inside the clamp's range, so both variants are smooth there.
    const std::vector<float> x = random_values(s.targets.heatmap.size(), -5.0, 5.0, 7);
    std::vector<float> grad(x.size());
    const double n = static_cast<double>(s.targets.num_peaks);
    (void)focal_loss(x, s.targets.heatmap, n, cfg, grad);
    expect_gradient(
        x, grad,
        [&](const std::vector<float>& v) { return focal_loss(v, s.targets.heatmap, n, cfg, {}); },
        1e-4);
  }
}

TEST(FocalLossTest, GeneralAlphaBetaGradient) {
  FocalLossConfig cfg;
  cfg.alpha = 1.5;
  cfg.beta = 2.0;
  const std::vector<float> x = random_values(60, -4.0, 4.0, 11);
  std::vector<float> g = random_values(60, 0.0, 1.0, 12);
  g[3] = 1.0F;
  g[17] = 1.0F;
  std::vector<float> grad(x.size());
  (void)focal_loss(x, g, 2.0, cfg, grad);
  expect_gradient(
      x, grad, [&](const std::vector<float>& v) { return focal_loss(v, g, 2.0, cfg, {}); }, 1e-4);
}

TEST(L1LossTest, GradientMatchesFiniteDifferencesAndLivesOnlyAtBoxPixels) {
  const Scene s = make_loss_scene();
  ASSERT_EQ(s.targets.entries.size(), 2U);
  RegressionLossConfig cfg;
  cfg.weights = {1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 0.5, 0.5};
  // Random predictions 0.3 .. 1.3 away from every target, so no difference crosses 0.
  std::vector<float> pred = random_values(s.targets.regression.size(), -1.0, 1.0, 5);
  for (const RegressionEntry& e : s.targets.entries) {
    for (std::size_t c = 0; c < kNumRegressionChannels; ++c) {
      float& v = pred[e.pixel * kNumRegressionChannels + c];
      v = e.target[c] + (v >= 0.0F ? 0.3F + v : -0.3F + v);
    }
  }
  std::vector<float> grad(pred.size());
  const double n = static_cast<double>(s.targets.num_box_labels);
  (void)l1_loss(pred, s.targets.entries, n, cfg, grad);
  expect_gradient(
      pred, grad,
      [&](const std::vector<float>& v) { return l1_loss(v, s.targets.entries, n, cfg, {}); }, 1e-4);
  for (std::size_t p = 0; p < s.targets.mask.size(); ++p) {
    for (std::size_t c = 0; c < kNumRegressionChannels; ++c) {
      if (s.targets.mask[p] == 0) {
        EXPECT_EQ(grad[p * kNumRegressionChannels + c], 0.0F);
      } else {
        EXPECT_NEAR(std::fabs(grad[p * kNumRegressionChannels + c]), cfg.weights[c] / n, 1e-7);
      }
    }
  }
}

TEST(L1LossTest, ZeroWeightChannelIsIgnored) {
  const Scene s = make_loss_scene();
  RegressionLossConfig cfg;
  cfg.weights[kZ] = 0.0;
  std::vector<float> pred(s.targets.regression);
  std::vector<float> grad(pred.size());
  EXPECT_EQ(l1_loss(pred, s.targets.entries, 2.0, cfg, grad), 0.0);  // perfect prediction
  for (const RegressionEntry& e : s.targets.entries) {
    pred[e.pixel * kNumRegressionChannels + kZ] += 3.0F;
  }
  EXPECT_EQ(l1_loss(pred, s.targets.entries, 2.0, cfg, grad), 0.0);
  pred[s.targets.entries[0].pixel * kNumRegressionChannels + kDx] += 0.5F;
  EXPECT_NEAR(l1_loss(pred, s.targets.entries, 2.0, cfg, grad), 0.25, 1e-6);
  EXPECT_THROW((void)l1_loss(std::vector<float>(7), s.targets.entries, 1.0, cfg, {}), AssignError);
}

TEST(L1LossTest, HeadingWeightDiscountsTheReversedHeadingOnly) {
  const Scene s = make_loss_scene();
  const RegressionEntry& e = s.targets.entries[0];
  const std::size_t sin_at = e.pixel * kNumRegressionChannels + kSinYaw;
  const std::size_t cos_at = e.pixel * kNumRegressionChannels + kCosYaw;
  // Every channel exact, but the yaw pair points the other way: plain L1 charges
  // 2 (|sin| + |cos|), the min term nothing.
  std::vector<float> reversed(s.targets.regression);
  reversed[sin_at] = -e.target[kSinYaw];
  reversed[cos_at] = -e.target[kCosYaw];
  const double plain = 2.0 * (std::fabs(e.target[kSinYaw]) + std::fabs(e.target[kCosYaw]));
  ASSERT_GT(plain, 1.0);
  RegressionLossConfig cfg;
  EXPECT_NEAR(l1_loss(reversed, s.targets.entries, 1.0, cfg, {}), plain, 1e-6);
  cfg.heading_weight = 0.25;
  EXPECT_NEAR(l1_loss(reversed, s.targets.entries, 1.0, cfg, {}), 0.25 * plain, 1e-6);
  cfg.heading_weight = 0.0;
  EXPECT_NEAR(l1_loss(reversed, s.targets.entries, 1.0, cfg, {}), 0.0, 1e-6);
  // Off by 0.1 on sin, nearer the true heading: the discount does not apply.
  std::vector<float> near(s.targets.regression);
  near[sin_at] += 0.1F;
  for (const double h : {0.0, 0.25, 1.0}) {
    cfg.heading_weight = h;
    EXPECT_NEAR(l1_loss(near, s.targets.entries, 1.0, cfg, {}), 0.1, 1e-6) << h;
  }
}

TEST(L1LossTest, HeadingWeightGradientMatchesFiniteDifferences) {
  const Scene s = make_loss_scene();
  ASSERT_EQ(s.targets.entries.size(), 2U);
  RegressionLossConfig cfg;
  cfg.weights = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5, 2.0};
  cfg.heading_weight = 0.3;
  // Channels 0.2 to 0.5 off (no kink within the step); the yaw pair of entry 0 lies nearer the
  // reversed heading, that of entry 1 nearer the true one, so both branches are checked.
  std::vector<float> pred(s.targets.regression);
  const std::vector<float> off = random_values(pred.size(), 0.2, 0.5, 9);
  for (std::size_t i = 0; i < s.targets.entries.size(); ++i) {
    const RegressionEntry& e = s.targets.entries[i];
    for (std::size_t c = 0; c < kNumRegressionChannels; ++c) {
      const std::size_t at = e.pixel * kNumRegressionChannels + c;
      const bool flip = i == 0 && (c == kSinYaw || c == kCosYaw);
      pred[at] = (flip ? -e.target[c] : e.target[c]) + ((c % 2 == 0) ? off[at] : -off[at]);
    }
  }
  std::vector<float> grad(pred.size());
  (void)l1_loss(pred, s.targets.entries, 2.0, cfg, grad);
  expect_gradient(
      pred, grad,
      [&](const std::vector<float>& v) { return l1_loss(v, s.targets.entries, 2.0, cfg, {}); },
      1e-4);
}

TEST(DirectionLossTest, CrossEntropyOfTheTargetsHalfTurnWithFiniteDifferenceGradient) {
  const Scene s = make_loss_scene();
  ASSERT_EQ(s.targets.entries.size(), 2U);
  const std::size_t pixels = s.targets.mask.size();
  std::vector<float> logits = random_values(pixels * 2, -2.0, 2.0, 11);
  std::vector<float> grad(logits.size());
  const double n = static_cast<double>(s.targets.num_box_labels);
  const double loss = direction_loss(logits, s.targets.entries, n, grad);
  double expected = 0.0;
  for (const RegressionEntry& e : s.targets.entries) {
    const double a = logits[e.pixel * 2];
    const double b = logits[e.pixel * 2 + 1];
    const int bin = detectors::direction_bin(std::atan2(e.target[kSinYaw], e.target[kCosYaw]));
    expected += std::log(std::exp(a) + std::exp(b)) - (bin == 0 ? a : b);
  }
  EXPECT_NEAR(loss, expected / n, 1e-6);
  expect_gradient(
      logits, grad,
      [&](const std::vector<float>& v) { return direction_loss(v, s.targets.entries, n, {}); },
      1e-4);
  for (std::size_t p = 0; p < pixels; ++p) {
    if (s.targets.mask[p] == 0) {
      EXPECT_EQ(grad[p * 2], 0.0F);
      EXPECT_EQ(grad[p * 2 + 1], 0.0F);
    } else {
      EXPECT_NEAR(grad[p * 2] + grad[p * 2 + 1], 0.0F, 1e-7);  // softmax minus one-hot sums to 0
    }
  }
  EXPECT_THROW((void)direction_loss(std::vector<float>(3), s.targets.entries, n, {}), AssignError);
  EXPECT_THROW((void)direction_loss(std::vector<float>(2), s.targets.entries, n, {}), AssignError);
}

TEST(CenterLossTest, NormalisersArePeaksAndBoxLabels) {
  const Scene s = make_loss_scene();
  ASSERT_EQ(s.targets.num_peaks, 5U);  // 2 boxes + 3 clusters
  ASSERT_EQ(s.targets.num_box_labels, 2U);
  const std::vector<float> logits = random_values(s.targets.heatmap.size(), -3.0, 3.0, 1);
  const std::vector<float> reg = random_values(s.targets.regression.size(), -2.0, 2.0, 2);
  const CenterLossConfig cfg;
  std::vector<float> gh(logits.size());
  std::vector<float> gr(reg.size());
  const CenterLoss loss = center_loss(logits, reg, s.targets, cfg, gh, gr);
  const double focal_sum = focal_loss(logits, s.targets.heatmap, 1.0, cfg.focal, {});
  const double l1_sum = l1_loss(reg, s.targets.entries, 1.0, cfg.regression, {});
  EXPECT_NEAR(loss.heatmap, focal_sum / 5.0, 1e-12);
  EXPECT_NEAR(loss.regression, l1_sum / 2.0, 1e-12);
  EXPECT_NEAR(loss.total, loss.heatmap + 0.25 * loss.regression, 1e-12);

  // One more cluster far from everything: its peak pixel adds little to the focal sum, but the
  // normaliser becomes 6; the regression normaliser stays 2.
  Scene more = s;
  SampleCluster far;
  far.cls = io::ObjectClass::car;
  far.centre = {9.5F, 0.5F, 0.0F};
  far.radius = 1.0F;
  more.sample.clusters.push_back(far);
  more.targets = assign(more.sample, more.cfg);
  EXPECT_EQ(more.targets.num_peaks, 6U);
  EXPECT_EQ(more.targets.num_box_labels, 2U);
  const CenterLoss loss6 = center_loss(logits, reg, more.targets, cfg, gh, gr);
  EXPECT_NEAR(loss6.heatmap * 6.0, focal_loss(logits, more.targets.heatmap, 1.0, cfg.focal, {}),
              1e-9);
  EXPECT_NEAR(loss6.regression, loss.regression, 1e-12);

  // Turning a box label into a cluster keeps 5 peaks but leaves 1 box label: the remaining
  // box's L1 is divided by 1, not 2.
  Scene fewer = s;
  fewer.sample.boxes.pop_back();
  SampleCluster ped;
  ped.cls = io::ObjectClass::pedestrian;
  ped.centre = box_cluster_centre(s.sample.points, s.sample.boxes[1].box);
  ped.radius = 1.0F;
  fewer.sample.clusters.push_back(ped);
  fewer.targets = assign(fewer.sample, fewer.cfg);
  EXPECT_EQ(fewer.targets.num_peaks, 5U);
  EXPECT_EQ(fewer.targets.num_box_labels, 1U);
  const CenterLoss loss1 = center_loss(logits, reg, fewer.targets, cfg, gh, gr);
  const double first_box =
      l1_loss(reg, std::span(s.targets.entries).first(1), 1.0, cfg.regression, {});
  EXPECT_GT(first_box, 0.0);
  EXPECT_NEAR(loss1.regression, first_box, 1e-12);
}

TEST(CenterLossTest, GradientsAreThoseOfTheTotal) {
  const Scene s = make_loss_scene();
  const std::vector<float> logits = random_values(s.targets.heatmap.size(), -3.0, 3.0, 3);
  std::vector<float> reg(s.targets.regression);
  for (std::size_t i = 0; i < reg.size(); ++i) {
    reg[i] += (i % 2 == 0) ? 0.7F : -0.6F;
  }
  CenterLossConfig cfg;
  cfg.regression_weight = 0.5;
  std::vector<float> gh(logits.size());
  std::vector<float> gr(reg.size());
  (void)center_loss(logits, reg, s.targets, cfg, gh, gr);
  expect_gradient(
      reg, gr,
      [&](const std::vector<float>& v) {
        return center_loss(logits, v, s.targets, cfg, {}, {}).total;
      },
      1e-4);
  expect_gradient(
      logits, gh,
      [&](const std::vector<float>& v) {
        return center_loss(v, reg, s.targets, cfg, {}, {}).total;
      },
      1e-4);
}

TEST(CenterLossTest, NoObjectNormalisesByOne) {
  Scene s;
  s.cfg.geometry = {0.0F, 0.0F, 1.0F, 4, 4};
  s.targets = assign(s.sample, s.cfg);
  const std::vector<float> logits(s.targets.heatmap.size(), 0.0F);
  const std::vector<float> reg(s.targets.regression.size(), 1.0F);
  const CenterLoss loss = center_loss(logits, reg, s.targets, {}, {}, {});
  // Every pixel negative at p = 0.5: 48 * 0.25 log 2.
  EXPECT_NEAR(loss.heatmap, 48.0 * 0.25 * std::log(2.0), 1e-9);
  EXPECT_EQ(loss.regression, 0.0);
}

}  // namespace
}  // namespace mixsup::train
