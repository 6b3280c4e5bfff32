#include "mixsup/train/optim.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/train/error.hpp"
#include "mixsup/train/init.hpp"

namespace mixsup::train {
namespace {

TEST(Init, KaimingNormalHasTheHeStandardDeviation) {
  std::vector<float> w(40000);
  const std::size_t fan_in = fan_in_conv2d(3, 32);  // 288
  kaiming_normal(w, fan_in, 7);
  double sum = 0.0;
  double sq = 0.0;
  for (const float v : w) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(w.size());
  const double mean = sum / n;
  const double stddev = std::sqrt(sq / n - mean * mean);
  const double want = std::sqrt(2.0 / static_cast<double>(fan_in));
  EXPECT_NEAR(mean, 0.0, 3.0 * want / std::sqrt(n));
  EXPECT_NEAR(stddev / want, 1.0, 0.02);
}

TEST(Init, KaimingUniformStaysInItsBoundWithTheSameVariance) {
  std::vector<float> w(40000);
  const std::size_t fan_in = fan_in_linear(64);
  kaiming_uniform(w, fan_in, 8);
  const double bound = std::sqrt(2.0) * std::sqrt(3.0 / 64.0);
  double sq = 0.0;
  float lo = 0.0F;
  float hi = 0.0F;
  for (const float v : w) {
    EXPECT_LE(std::abs(v), bound);
    sq += static_cast<double>(v) * v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(w.size())) / std::sqrt(2.0 / 64.0), 1.0, 0.02);
  EXPECT_LT(lo, -0.95 * bound);  // the whole interval is used
  EXPECT_GT(hi, 0.95 * bound);
}

TEST(Init, SeedsAreReproducibleAndDistinct) {
  std::vector<float> a(100);
  std::vector<float> b(100);
  std::vector<float> c(100);
  kaiming_normal(a, 10, 42);
  kaiming_normal(b, 10, 42);
  kaiming_normal(c, 10, 43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_THROW(kaiming_normal(a, 0, 1), TrainError);
  EXPECT_THROW(kaiming_uniform(a, 4, 1, -1.0), TrainError);
}

TEST(Init, ConstantAndPriorBias) {
  std::vector<float> b(5, 1.0F);
  const float heat = prior_bias(0.1);
  EXPECT_NEAR(heat, -2.1972246F, 1e-6F);  // -log(9)
  constant_init(b, heat);
  for (const float v : b) {
    EXPECT_EQ(v, heat);
    EXPECT_NEAR(1.0 / (1.0 + std::exp(-static_cast<double>(v))), 0.1, 1e-7);
  }
  EXPECT_THROW(static_cast<void>(prior_bias(1.0)), TrainError);
}

TEST(Adam, ConvergesOnAQuadratic) {
  // f(x) = sum a_i (x_i - c_i)^2 with curvatures three orders of magnitude apart: Adam's
  // per-coordinate scaling must handle both.
  const std::vector<double> a = {0.01, 1.0, 10.0, 0.5};
  const std::vector<double> c = {3.0, -2.0, 0.5, 1.0};
  std::vector<float> x(4, 0.0F);
  std::vector<float> g(4, 0.0F);
  Adam adam({{x, g, false}}, AdamConfig{});
  const OneCycle schedule({2000, 0.1, 0.3, 10.0, 1e3});
  for (std::int64_t t = 0; t < 2000; ++t) {
    for (std::size_t i = 0; i < 4; ++i) {
      g[i] = static_cast<float>(2.0 * a[i] * (x[i] - c[i]));
    }
    adam.step(schedule.lr(t));
  }
  EXPECT_EQ(adam.steps(), 2000);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(x[i], c[i], 1e-3) << i;
  }
}

TEST(Adam, FirstStepMovesByTheLearningRate) {
  // Bias correction makes the first step exactly lr * sign(g) (up to epsilon).
  std::vector<float> x = {1.0F, -1.0F};
  const std::vector<float> g = {0.3F, -2e-3F};
  Adam adam({{x, g}}, AdamConfig{});
  adam.step(0.01);
  EXPECT_NEAR(x[0], 0.99F, 1e-6F);
  EXPECT_NEAR(x[1], -0.99F, 1e-5F);
}

TEST(AdamW, DecaysWeightsDecoupledFromTheGradient) {
  // With zero gradient the moments stay 0, so AdamW only decays: p_t = p_0 (1 - lr wd)^t.
  std::vector<float> w = {2.0F, -4.0F};
  std::vector<float> bias = {2.0F};
  const std::vector<float> zero2(2, 0.0F);
  const std::vector<float> zero1(1, 0.0F);
  AdamConfig cfg;
  cfg.weight_decay = 0.05;
  Adam adamw({{w, zero2, true}, {bias, zero1, false}}, cfg);
  constexpr double kLr = 0.1;
  for (int t = 0; t < 50; ++t) {
    adamw.step(kLr);
  }
  const double factor = std::pow(1.0 - kLr * 0.05, 50);
  EXPECT_NEAR(w[0], 2.0 * factor, 1e-5);
  EXPECT_NEAR(w[1], -4.0 * factor, 1e-5);
  EXPECT_EQ(bias[0], 2.0F);  // excluded from decay

  // Classic Adam's L2 term goes through the moments instead: each step moves by about lr, a
  // different trajectory from the decoupled one.
  std::vector<float> w2 = {2.0F, -4.0F};
  cfg.decoupled = false;
  Adam adam_l2({{w2, zero2}}, cfg);
  adam_l2.step(kLr);
  EXPECT_NEAR(w2[0], 2.0 - kLr, 1e-5);
  EXPECT_NEAR(w2[1], -4.0 + kLr, 1e-5);
}

TEST(Adam, RejectsBadInput) {
  std::vector<float> x(3);
  std::vector<float> g(2);
  EXPECT_THROW(Adam({{x, g}}, AdamConfig{}), TrainError);
  AdamConfig bad;
  bad.beta1 = 1.0;
  EXPECT_THROW(Adam({}, bad), TrainError);
}

TEST(OneCycle, WarmsUpToThePeakThenAnnealsToTheEnd) {
  const OneCycleConfig cfg{101, 2e-3, 0.3, 10.0, 100.0};
  const OneCycle s(cfg);
  EXPECT_DOUBLE_EQ(s.warmup_end(), 30.0);
  EXPECT_DOUBLE_EQ(s.lr(0), 2e-4);
  EXPECT_DOUBLE_EQ(s.lr(30), 2e-3);
  EXPECT_NEAR(s.lr(100), 2e-6, 1e-18);
  EXPECT_NEAR(s.lr(500), 2e-6, 1e-18);                // past the end it stays there
  EXPECT_NEAR(s.lr(15), (2e-4 + 2e-3) / 2.0, 1e-15);  // cosine midpoint of the warm-up
  EXPECT_NEAR(s.lr(65), (2e-3 + 2e-6) / 2.0, 1e-15);  // and of the annealing
  for (std::int64_t t = 1; t <= 30; ++t) {
    EXPECT_GT(s.lr(t), s.lr(t - 1)) << t;
  }
  for (std::int64_t t = 31; t <= 100; ++t) {
    EXPECT_LT(s.lr(t), s.lr(t - 1)) << t;
  }
  EXPECT_THROW(OneCycle({1, 1e-3, 0.3, 10.0, 100.0}), TrainError);
  EXPECT_THROW(OneCycle({100, 1e-3, 1.0, 10.0, 100.0}), TrainError);
}

TEST(ClipGradNorm, ScalesTheGlobalNormExactly) {
  std::vector<float> a = {3.0F, -4.0F, 1.0F};
  std::vector<float> b = {2.0F, 0.5F};
  const std::vector<float> a0 = a;
  const std::vector<float> b0 = b;
  const std::vector<std::span<float>> grads = {a, b};
  const std::vector<std::span<const float>> views = {a, b};
  const double before = global_grad_norm(views);
  EXPECT_NEAR(before, std::sqrt(9.0 + 16.0 + 1.0 + 4.0 + 0.25), 1e-12);
  EXPECT_DOUBLE_EQ(clip_grad_norm(grads, 2.0), before);
  EXPECT_NEAR(global_grad_norm(views), 2.0, 1e-6);
  const double scale = 2.0 / before;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i], a0[i] * scale, 1e-6);  // direction kept
  }
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_NEAR(b[i], b0[i] * scale, 1e-6);
  }
  // Under the threshold nothing changes.
  const std::vector<float> a1 = a;
  EXPECT_NEAR(clip_grad_norm(grads, 10.0), 2.0, 1e-6);
  EXPECT_EQ(a, a1);
  EXPECT_THROW(static_cast<void>(clip_grad_norm(grads, 0.0)), TrainError);
}

}  // namespace
}  // namespace mixsup::train
