#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/pillars.hpp"
#include "mixsup/train/backward.hpp"

#include "grad_check.hpp"

namespace mixsup::train {
namespace {

using nn::AlignedBuffer;
using nn::Shape;
using test::cview;
using test::expect_gradient;
using test::ok;
using test::random_buffer;
using test::view;

constexpr float kLayerEps = 1e-2F;

TEST(LinearBackward, MatchesFiniteDifferences) {
  const Shape in_s = Shape::matrix(7, 5);
  const Shape out_s = Shape::matrix(7, 3);
  AlignedBuffer x = random_buffer(in_s.size(), 1);
  AlignedBuffer w = random_buffer(15, 2);
  AlignedBuffer b = random_buffer(3, 3);
  AlignedBuffer r = random_buffer(out_s.size(), 4);
  AlignedBuffer y(out_s.size());
  AlignedBuffer scratch(nn::plan_linear(in_s, 3).scratch_floats);
  const auto loss = [&] {
    ok(nn::linear(cview(x, in_s), {w.span(), b.span()}, view(y, out_s), scratch.span()));
    return test::dot(r.span(), y.span());
  };
  AlignedBuffer dx(in_s.size());
  AlignedBuffer dw(15);
  AlignedBuffer db(3);
  linear_backward(cview(x, in_s), w.span(), cview(r, out_s), view(dx, in_s), dw.span(), db.span());
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "dX");
  expect_gradient(dw.span(), w.span(), loss, kLayerEps, "dW");
  expect_gradient(db.span(), b.span(), loss, kLayerEps, "db");

  // Parameter gradients accumulate; the input gradient is overwritten.
  const std::vector<float> dw1(dw.span().begin(), dw.span().end());
  const std::vector<float> dx1(dx.span().begin(), dx.span().end());
  linear_backward(cview(x, in_s), w.span(), cview(r, out_s), view(dx, in_s), dw.span(), {});
  for (std::size_t i = 0; i < dw1.size(); ++i) {
    EXPECT_FLOAT_EQ(dw[i], 2.0F * dw1[i]);
  }
  for (std::size_t i = 0; i < dx1.size(); ++i) {
    EXPECT_FLOAT_EQ(dx[i], dx1[i]);
  }
}

// Positive control for the checker: the classic layout bug (dW computed as [out_c][in_c]
// instead of [in_c][out_c]) must come out far above the threshold.
TEST(GradientCheck, CatchesATransposedWeightGradient) {
  const Shape in_s = Shape::matrix(7, 5);
  const Shape out_s = Shape::matrix(7, 3);
  AlignedBuffer x = random_buffer(in_s.size(), 1);
  AlignedBuffer w = random_buffer(15, 2);
  AlignedBuffer r = random_buffer(out_s.size(), 4);
  AlignedBuffer y(out_s.size());
  AlignedBuffer scratch(nn::plan_linear(in_s, 3).scratch_floats);
  const auto loss = [&] {
    ok(nn::linear(cview(x, in_s), {w.span(), {}}, view(y, out_s), scratch.span()));
    return test::dot(r.span(), y.span());
  };
  AlignedBuffer dw(15);
  linear_backward(cview(x, in_s), w.span(), cview(r, out_s), {}, dw.span(), {});
  std::vector<float> transposed(15);
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t o = 0; o < 3; ++o) {
      transposed[o * 5 + i] = dw[i * 3 + o];
    }
  }
  const std::vector<double> numeric = test::numeric_gradient(w.span(), loss, kLayerEps);
  EXPECT_LT(test::relative_error(dw.span(), numeric), test::kMaxRelativeError);
  EXPECT_GT(test::relative_error(transposed, numeric), 100.0 * test::kMaxRelativeError);
}

TEST(LinearBackward, RejectsMismatchedShapes) {
  AlignedBuffer x(10);
  AlignedBuffer w(6);
  AlignedBuffer g(6);
  AlignedBuffer dw(5);
  EXPECT_THROW(linear_backward(cview(x, Shape::matrix(2, 5)), w.span(),
                               cview(g, Shape::matrix(2, 3)), {}, {}, {}),
               TrainError);  // weight 6 != 5 * 3
  AlignedBuffer w15(15);
  EXPECT_THROW(linear_backward(cview(x, Shape::matrix(2, 5)), w15.span(),
                               cview(g, Shape::matrix(2, 3)), {}, dw.span(), {}),
               TrainError);  // grad_weight 5 != 15
}

// Inputs at least 0.1 away from ReLU's kink, so a 1e-2 step never crosses it.
AlignedBuffer away_from_zero(std::size_t n, std::uint64_t seed) {
  AlignedBuffer b = random_buffer(n, seed, 0.1, 1.0);
  SeededRandom sign(seed + 100);
  for (std::size_t i = 0; i < n; ++i) {
    if (sign.uniform() < 0.5) {
      b[i] = -b[i];
    }
  }
  return b;
}

TEST(ActivationBackward, ReluMatchesFiniteDifferences) {
  const Shape s{2, 3, 5, 3};
  AlignedBuffer x = away_from_zero(s.size(), 5);
  AlignedBuffer r = random_buffer(s.size(), 6);
  AlignedBuffer y(s.size());
  const auto loss = [&] {
    ok(nn::relu(cview(x, s), view(y, s)));
    return test::dot(r.span(), y.span());
  };
  static_cast<void>(loss());
  AlignedBuffer dx(s.size());
  relu_backward(cview(y, s), cview(r, s), view(dx, s));
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "relu dX");
  // In place on the gradient.
  relu_backward(cview(y, s), cview(r, s), view(r, s));
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(r[i], dx[i]);
  }
}

TEST(ActivationBackward, SigmoidMatchesFiniteDifferences) {
  const Shape s{1, 5, 3, 7};
  AlignedBuffer x = random_buffer(s.size(), 7, -3.0, 3.0);
  AlignedBuffer r = random_buffer(s.size(), 8);
  AlignedBuffer y(s.size());
  const auto loss = [&] {
    ok(nn::sigmoid(cview(x, s), view(y, s)));
    return test::dot(r.span(), y.span());
  };
  static_cast<void>(loss());
  AlignedBuffer dx(s.size());
  sigmoid_backward(cview(y, s), cview(r, s), view(dx, s));
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "sigmoid dX");
}

TEST(BatchNormBackward, MatchesFiniteDifferences) {
  const Shape s{3, 2, 3, 5};  // 18 rows
  const float bn_eps = 1e-3F;
  AlignedBuffer x = random_buffer(s.size(), 9, -1.0, 2.0);
  AlignedBuffer gamma = random_buffer(5, 10, 0.5, 1.5);
  AlignedBuffer beta = random_buffer(5, 11);
  AlignedBuffer r = random_buffer(s.size(), 12);
  AlignedBuffer y(s.size());
  AlignedBuffer mean(5);
  AlignedBuffer var(5);
  const auto loss = [&] {
    ok(nn::batch_norm_train(cview(x, s), gamma.span(), beta.span(), bn_eps, view(y, s),
                            {mean.span(), var.span()}));
    return test::dot(r.span(), y.span());
  };
  static_cast<void>(loss());
  AlignedBuffer dx(s.size());
  AlignedBuffer dgamma(5);
  AlignedBuffer dbeta(5);
  batch_norm_backward(cview(x, s), gamma.span(), mean.span(), var.span(), bn_eps, cview(r, s),
                      view(dx, s), dgamma.span(), dbeta.span());
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "bn dX");
  expect_gradient(dgamma.span(), gamma.span(), loss, kLayerEps, "bn dgamma");
  expect_gradient(dbeta.span(), beta.span(), loss, kLayerEps, "bn dbeta");
}

TEST(PillarMaxBackward, RoutesToTheArgmaxPoint) {
  constexpr std::ptrdiff_t kPoints = 13;
  constexpr std::ptrdiff_t kC = 3;
  constexpr std::ptrdiff_t kPillars = 5;
  const Shape pts = Shape::matrix(kPoints, kC);
  const Shape out_s = Shape::matrix(kPillars, kC);
  // Distinct values 0.05 apart (a shuffled grid), so a 1e-2 step never changes a winner.
  AlignedBuffer x(pts.size());
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  SeededRandom rng(13);
  for (std::size_t i = order.size() - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1));
    std::swap(order[i], order[j]);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    x[i] = -1.0F + 0.05F * static_cast<float>(order[i]);
  }
  // Pillar 3 is empty; point 6 is dropped.
  const std::vector<std::int32_t> pillar_of = {0, 1, 2, 0, 4, 1, -1, 2, 2, 0, 4, 1, 0};
  AlignedBuffer r = random_buffer(out_s.size(), 14);
  AlignedBuffer y(out_s.size());
  std::vector<std::int32_t> argmax(out_s.size());
  const auto loss = [&] {
    ok(nn::pillar_max(cview(x, pts), pillar_of, view(y, out_s), argmax));
    return test::dot(r.span(), y.span());
  };
  static_cast<void>(loss());
  AlignedBuffer dx(pts.size());
  pillar_max_backward(argmax, cview(r, out_s), view(dx, pts));
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "pillar max dX");
  for (std::ptrdiff_t ch = 0; ch < kC; ++ch) {
    EXPECT_EQ(dx[static_cast<std::size_t>(6 * kC + ch)], 0.0F);  // dropped point
  }
  std::vector<std::int32_t> bad = argmax;
  bad[0] = static_cast<std::int32_t>(kPoints);
  EXPECT_THROW(pillar_max_backward(bad, cview(r, out_s), view(dx, pts)), TrainError);
}

TEST(ScatterBackward, GathersAndLetsTheLaterDuplicateWin) {
  const Shape canvas{2, 3, 4, 3};
  const std::vector<nn::BevCoord> coords = {{0, 0, 1}, {1, 2, 3}, {0, 2, 0},
                                            {1, 0, 0}, {0, 1, 2}, {1, 2, 3}};  // 1 and 5 share
  const Shape pil = Shape::matrix(static_cast<std::ptrdiff_t>(coords.size()), 3);
  AlignedBuffer x = random_buffer(pil.size(), 15);
  AlignedBuffer r = random_buffer(canvas.size(), 16);
  AlignedBuffer y(canvas.size());
  const auto loss = [&] {
    ok(nn::scatter_to_bev(cview(x, pil), coords, view(y, canvas)));
    return test::dot(r.span(), y.span());
  };
  AlignedBuffer dx(pil.size());
  scatter_to_bev_backward(coords, cview(r, canvas), view(dx, pil));
  expect_gradient(dx.span(), x.span(), loss, kLayerEps, "scatter dX");
  for (std::size_t ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(dx[3 + ch], 0.0F);  // pillar 1 was overwritten by pillar 5
  }
  const std::vector<nn::BevCoord> outside = {{0, 0, 1}, {2, 0, 0}};
  AlignedBuffer d2(6);
  EXPECT_THROW(scatter_to_bev_backward(outside, cview(r, canvas), view(d2, Shape::matrix(2, 3))),
               TrainError);
}

TEST(ConcatBackward, SplitsChannels) {
  const std::vector<Shape> shapes = {{2, 3, 2, 2}, {2, 3, 2, 3}, {2, 3, 2, 1}};
  const Shape out_s{2, 3, 2, 6};
  std::vector<AlignedBuffer> xs;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    xs.push_back(random_buffer(shapes[i].size(), 17 + i));
  }
  AlignedBuffer r = random_buffer(out_s.size(), 21);
  AlignedBuffer y(out_s.size());
  const auto loss = [&] {
    std::vector<nn::ConstTensor> in;
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      in.push_back(cview(xs[i], shapes[i]));
    }
    ok(nn::concat_channels(in, view(y, out_s)));
    return test::dot(r.span(), y.span());
  };
  std::vector<AlignedBuffer> dxs;
  std::vector<nn::Tensor> grads;
  for (const Shape& s : shapes) {
    dxs.emplace_back(s.size());
    grads.push_back(view(dxs.back(), s));
  }
  concat_channels_backward(cview(r, out_s), grads);
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    expect_gradient(dxs[i].span(), xs[i].span(), loss, kLayerEps,
                    "concat input " + std::to_string(i));
  }
  EXPECT_THROW(concat_channels_backward(cview(r, out_s), std::span(grads).first(2)), TrainError);
}

}  // namespace
}  // namespace mixsup::train
