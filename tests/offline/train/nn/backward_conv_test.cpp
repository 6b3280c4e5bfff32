#include <cstddef>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/nn/conv.hpp"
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

constexpr float kEps = 1e-2F;

struct ConvCase {
  int kernel;
  int stride;
  int pad;
};

class Conv2dBackward : public ::testing::TestWithParam<ConvCase> {};

TEST_P(Conv2dBackward, MatchesFiniteDifferences) {
  const ConvCase cc = GetParam();
  nn::Conv2dParams p;
  p.kernel = cc.kernel;
  p.stride = cc.stride;
  p.pad = cc.pad;
  const Shape in_s{2, 7, 6, 3};  // odd sizes: the last stride-2 window is partial
  constexpr std::ptrdiff_t kOut = 4;
  const nn::LayerPlan plan = nn::plan_conv2d(p, in_s, kOut);
  ASSERT_EQ(plan.status, nn::Status::ok);
  const Shape out_s = plan.output;
  const std::size_t wsize = static_cast<std::size_t>(cc.kernel * cc.kernel * in_s.c * kOut);
  const auto seed = static_cast<std::uint64_t>(cc.kernel * 100 + cc.stride * 10 + cc.pad);
  AlignedBuffer x = random_buffer(in_s.size(), seed);
  AlignedBuffer w = random_buffer(wsize, seed + 1);
  AlignedBuffer b = random_buffer(kOut, seed + 2);
  AlignedBuffer r = random_buffer(out_s.size(), seed + 3);
  AlignedBuffer y(out_s.size());
  AlignedBuffer scratch(plan.scratch_floats);
  const auto loss = [&] {
    ok(nn::conv2d(p, cview(x, in_s), {w.span(), b.span()}, view(y, out_s), scratch.span()));
    return test::dot(r.span(), y.span());
  };
  AlignedBuffer dx(in_s.size());
  AlignedBuffer dw(wsize);
  AlignedBuffer db(kOut);
  conv2d_backward(p, cview(x, in_s), w.span(), cview(r, out_s), view(dx, in_s), dw.span(),
                  db.span());
  const std::string name = "k" + std::to_string(cc.kernel) + " s" + std::to_string(cc.stride) +
                           " p" + std::to_string(cc.pad);
  expect_gradient(dx.span(), x.span(), loss, kEps, name + " dX");
  expect_gradient(dw.span(), w.span(), loss, kEps, name + " dW");
  expect_gradient(db.span(), b.span(), loss, kEps, name + " db");
}

INSTANTIATE_TEST_SUITE_P(Shapes, Conv2dBackward,
                         ::testing::Values(ConvCase{1, 1, 0}, ConvCase{1, 2, 0}, ConvCase{3, 1, 1},
                                           ConvCase{3, 2, 1}, ConvCase{3, 1, 0},
                                           ConvCase{3, 2, 2}));

TEST(Conv2dBackwardErrors, RejectsFusedActivationAndWrongShapes) {
  nn::Conv2dParams p;
  const Shape in_s{1, 4, 4, 2};
  AlignedBuffer x(in_s.size());
  AlignedBuffer w(3 * 3 * 2 * 5);
  AlignedBuffer g(Shape{1, 4, 4, 5}.size());
  p.activation = nn::Activation::relu;
  EXPECT_THROW(conv2d_backward(p, cview(x, in_s), w.span(), cview(g, {1, 4, 4, 5}), {}, {}, {}),
               TrainError);
  p.activation = nn::Activation::none;
  EXPECT_THROW(conv2d_backward(p, cview(x, in_s), w.span(), cview(g, {1, 4, 3, 5}), {}, {}, {}),
               TrainError);
  EXPECT_THROW(
      conv2d_backward(p, cview(x, in_s), w.span().first(10), cview(g, {1, 4, 4, 5}), {}, {}, {}),
      TrainError);
}

class ConvTransposeBackward : public ::testing::TestWithParam<int> {};

TEST_P(ConvTransposeBackward, MatchesFiniteDifferences) {
  const int s = GetParam();
  nn::ConvTranspose2dParams p;
  p.stride = s;
  const Shape in_s{2, 3, 5, 3};
  constexpr std::ptrdiff_t kOut = 2;
  const nn::LayerPlan plan = nn::plan_conv_transpose2d(p, in_s, kOut);
  ASSERT_EQ(plan.status, nn::Status::ok);
  const Shape out_s = plan.output;
  const std::size_t wsize = static_cast<std::size_t>(in_s.c * s * s * kOut);
  const auto seed = static_cast<std::uint64_t>(500 + s);
  AlignedBuffer x = random_buffer(in_s.size(), seed);
  AlignedBuffer w = random_buffer(wsize, seed + 1);
  AlignedBuffer b = random_buffer(kOut, seed + 2);
  AlignedBuffer r = random_buffer(out_s.size(), seed + 3);
  AlignedBuffer y(out_s.size());
  AlignedBuffer scratch(plan.scratch_floats);
  const auto loss = [&] {
    ok(nn::conv_transpose2d(p, cview(x, in_s), {w.span(), b.span()}, view(y, out_s),
                            scratch.span()));
    return test::dot(r.span(), y.span());
  };
  AlignedBuffer dx(in_s.size());
  AlignedBuffer dw(wsize);
  AlignedBuffer db(kOut);
  conv_transpose2d_backward(p, cview(x, in_s), w.span(), cview(r, out_s), view(dx, in_s), dw.span(),
                            db.span());
  const std::string name = "stride " + std::to_string(s);
  expect_gradient(dx.span(), x.span(), loss, kEps, name + " dX");
  expect_gradient(dw.span(), w.span(), loss, kEps, name + " dW");
  expect_gradient(db.span(), b.span(), loss, kEps, name + " db");
}

INSTANTIATE_TEST_SUITE_P(Strides, ConvTransposeBackward, ::testing::Values(1, 2, 4));

}  // namespace
}  // namespace mixsup::train
