// SECOND's losses for anchor-pillar: values, finite-difference gradients, MixSup's normalisers.

#include "mixsup/train/assign/anchor_loss.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {
namespace {

std::vector<float> anchor_random_values(std::size_t n, double lo, double hi, std::uint64_t seed) {
  labels::Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) {
    x = static_cast<float>(labels::uniform(rng, lo, hi));
  }
  return v;
}

// Central differences with the step measured on the float values actually used.
template <class Loss>
void expect_anchor_gradient(std::vector<float> x, const std::vector<float>& grad, Loss loss,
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

std::vector<AnchorLabel> mixed_labels(std::size_t n) {
  std::vector<AnchorLabel> labels(n);
  for (std::size_t i = 0; i < n; ++i) {
    labels[i] = i % 5 == 0   ? AnchorLabel::positive
                : i % 7 == 0 ? AnchorLabel::ignore
                             : AnchorLabel::negative;
  }
  return labels;
}

TEST(AnchorFocalLoss, ValuesAtHandPickedLogitsAndIgnoredAnchorsCountNothing) {
  const AnchorLossConfig c;
  const std::vector<float> x = {0.0F, 0.0F, 3.0F};
  const std::vector<AnchorLabel> labels = {AnchorLabel::positive, AnchorLabel::negative,
                                           AnchorLabel::ignore};
  std::vector<float> grad(3);
  const double loss = anchor_focal_loss(x, labels, 1.0, c, grad);
  // p = 0.5: positive 0.25 * 0.25 * log 2, negative 0.75 * 0.25 * log 2.
  EXPECT_NEAR(loss, (0.0625 + 0.1875) * std::log(2.0), 1e-12);
  EXPECT_EQ(grad[2], 0.0F);
  EXPECT_LT(grad[0], 0.0F);  // a positive wants a larger logit
  EXPECT_GT(grad[1], 0.0F);
  EXPECT_NEAR(anchor_focal_loss(x, labels, 4.0, c, {}), loss / 4.0, 1e-12);
  EXPECT_NEAR(anchor_focal_loss(x, labels, 0.0, c, {}), loss, 1e-12) << "clamped to 1";
  EXPECT_TRUE(std::isfinite(anchor_focal_loss(
      std::vector<float>{80.0F, -80.0F},
      std::vector<AnchorLabel>{AnchorLabel::negative, AnchorLabel::positive}, 1.0, c, {})));
}

TEST(AnchorFocalLoss, GradientMatchesFiniteDifferences) {
  const std::vector<float> x = anchor_random_values(60, -4.0, 4.0, 3);
  const std::vector<AnchorLabel> labels = mixed_labels(x.size());
  for (const double gamma : {2.0, 1.5}) {
    AnchorLossConfig c;
    c.gamma = gamma;
    std::vector<float> grad(x.size());
    (void)anchor_focal_loss(x, labels, 7.0, c, grad);
    expect_anchor_gradient(
        x, grad,
        [&](const std::vector<float>& v) { return anchor_focal_loss(v, labels, 7.0, c, {}); },
        1e-3);
  }
}

std::vector<AnchorRegressionEntry> some_entries() {
  std::vector<AnchorRegressionEntry> entries;
  for (std::uint32_t a : {1U, 4U, 9U}) {
    AnchorRegressionEntry e;
    e.anchor = a;
    for (std::size_t c = 0; c < 7; ++c) {
      e.target[c] = 0.1F * static_cast<float>(c) - 0.2F * static_cast<float>(a % 3);
    }
    e.direction = static_cast<std::int32_t>(a % 2);
    entries.push_back(e);
  }
  return entries;
}

TEST(AnchorBoxLoss, SmoothL1WithTheSinDifferenceOfTheYaw) {
  AnchorLossConfig c;
  AnchorRegressionEntry e;
  e.anchor = 0;
  std::vector<float> pred(7, 0.0F);
  pred[0] = 0.05F;               // inside beta: 0.5 d^2 / beta
  pred[1] = 1.0F;                // outside: |d| - beta / 2
  pred[6] = 3.14159265F + 0.5F;  // the yaw half a radian past a half turn: sin(d) = -sin(0.5)
  const double want = 0.5 * 0.05 * 0.05 * 9.0 + (1.0 - 0.5 / 9.0) + (std::sin(0.5) - 0.5 / 9.0);
  EXPECT_NEAR(anchor_box_loss(pred, std::span(&e, 1), 1.0, c, {}), want, 1e-6);
  // A yaw off by exactly pi costs nothing: the direction loss tells the two apart.
  std::fill(pred.begin(), pred.end(), 0.0F);
  pred[6] = 3.14159265F;
  EXPECT_NEAR(anchor_box_loss(pred, std::span(&e, 1), 1.0, c, {}), 0.0, 1e-6);
  e.anchor = 1;
  EXPECT_THROW((void)anchor_box_loss(pred, std::span(&e, 1), 1.0, c, {}), AssignError);
}

TEST(AnchorBoxLoss, GradientMatchesFiniteDifferencesAndLivesOnlyAtTheEntries) {
  const std::vector<AnchorRegressionEntry> entries = some_entries();
  const std::vector<float> x = anchor_random_values(12 * 7, -1.5, 1.5, 5);
  AnchorLossConfig c;
  c.code_weights = {1.0, 2.0, 0.5, 1.0, 1.0, 1.0, 1.5};
  std::vector<float> grad(x.size());
  (void)anchor_box_loss(x, entries, 3.0, c, grad);
  for (std::size_t a = 0; a < 12; ++a) {
    const bool entry = a == 1 || a == 4 || a == 9;
    for (std::size_t k = 0; k < 7; ++k) {
      if (!entry) {
        EXPECT_EQ(grad[a * 7 + k], 0.0F);
      }
    }
  }
  expect_anchor_gradient(
      x, grad, [&](const std::vector<float>& v) { return anchor_box_loss(v, entries, 3.0, c, {}); },
      2e-3);
}

TEST(AnchorDirectionLoss, CrossEntropyWithFiniteDifferenceGradient) {
  const std::vector<AnchorRegressionEntry> entries = some_entries();
  std::vector<float> x(12 * 2, 0.0F);
  EXPECT_NEAR(anchor_direction_loss(x, entries, 3.0, {}), std::log(2.0), 1e-12);
  x = anchor_random_values(12 * 2, -2.0, 2.0, 9);
  std::vector<float> grad(x.size());
  (void)anchor_direction_loss(x, entries, 3.0, grad);
  expect_anchor_gradient(
      x, grad,
      [&](const std::vector<float>& v) { return anchor_direction_loss(v, entries, 3.0, {}); },
      1e-3);
}

TEST(AnchorLossTotal, NormalisesClassificationByAllPositivesAndGeometryByBoxPositives) {
  AnchorTargets t;
  t.labels = mixed_labels(12);  // anchors 0, 5, 10 positive
  t.entries = some_entries();
  t.positives = 5;  // as if two more were cluster positives elsewhere in the batch
  t.box_positives = 3;
  const std::vector<float> logits = anchor_random_values(12, -2.0, 2.0, 1);
  const std::vector<float> res = anchor_random_values(12 * 7, -1.0, 1.0, 2);
  const std::vector<float> dir = anchor_random_values(12 * 2, -1.0, 1.0, 4);
  const AnchorLossConfig c;
  std::vector<float> gl(logits.size());
  std::vector<float> gr(res.size());
  std::vector<float> gd(dir.size());
  const AnchorLoss l = anchor_loss(logits, res, dir, t, c, gl, gr, gd);
  EXPECT_NEAR(l.classification, anchor_focal_loss(logits, t.labels, 1.0, c, {}) / 5.0, 1e-12);
  EXPECT_NEAR(l.box, anchor_box_loss(res, t.entries, 1.0, c, {}) / 3.0, 1e-12);
  EXPECT_NEAR(l.direction, anchor_direction_loss(dir, t.entries, 1.0, {}) / 3.0, 1e-12);
  EXPECT_NEAR(l.total, l.classification + 2.0 * l.box + 0.2 * l.direction, 1e-12);
  // The gradients are those of the total.
  std::vector<float> all = logits;
  all.insert(all.end(), res.begin(), res.end());
  all.insert(all.end(), dir.begin(), dir.end());
  std::vector<float> grad = gl;
  grad.insert(grad.end(), gr.begin(), gr.end());
  grad.insert(grad.end(), gd.begin(), gd.end());
  expect_anchor_gradient(
      all, grad,
      [&](const std::vector<float>& v) {
        const std::span<const float> s(v);
        return anchor_loss(s.first(12), s.subspan(12, 84), s.subspan(96, 24), t, c, {}, {}, {})
            .total;
      },
      2e-3);
}

}  // namespace
}  // namespace mixsup::train
