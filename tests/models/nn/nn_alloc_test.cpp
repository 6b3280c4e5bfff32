// Every layer's forward runs on the runtime's hot path: none may touch the heap. The counter
// interposes this binary's allocator; the controls show it sees heap calls, including the one
// an ordinary Eigen product of convolution size makes (why gemm.cpp brings its own blocking).

#include <algorithm>
#include <array>
#include <cstdlib>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/pillars.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/heap_counting_test.hpp"

#include "nn_reference.hpp"

namespace mixsup::nn {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::HeapCounts;

using mixsup::testing::escape;

using NnAllocTest = mixsup::testing::HeapCountingTest;

TEST_F(NnAllocTest, CounterSeesHeapCalls) {
  HeapCounts c;
  {
    CountHeapCalls scope;
    void* m = std::malloc(64);
    escape(m);
    std::free(m);
    std::vector<float> v(100);
    escape(v.data());
    c = scope.counts();
  }
  EXPECT_EQ(c.allocations, 2U);
  EXPECT_EQ(c.frees, 1U);
}

TEST_F(NnAllocTest, PlainEigenProductOfConvolutionSizeAllocates) {
  // 64 x 576 times 576 x 512: Eigen's packing blocks exceed its 128 KiB stack limit.
  const Eigen::MatrixXf a = Eigen::MatrixXf::Ones(64, 576);
  const Eigen::MatrixXf b = Eigen::MatrixXf::Ones(576, 512);
  Eigen::MatrixXf c = Eigen::MatrixXf::Zero(64, 512);
  HeapCounts counts;
  {
    CountHeapCalls scope;
    c.noalias() += a * b;
    counts = scope.counts();
  }
  EXPECT_GT(counts.allocations, 0U);
  EXPECT_EQ(c(3, 7), 576.0F);
}

TEST_F(NnAllocTest, EveryForwardIsAllocationFree) {
  testing::Rng rng(7);
  // Sizes large enough that every kernel takes its multi-block path.
  const Shape map{1, 40, 37, 64};
  const AlignedBuffer x = testing::random_buffer(map.size(), rng);
  const AlignedBuffer w3 = testing::random_buffer(9 * 64 * 64, rng, -0.1, 0.1);
  const AlignedBuffer w1 = testing::random_buffer(64 * 64, rng, -0.1, 0.1);
  const AlignedBuffer wt = testing::random_buffer(64 * 16 * 32, rng, -0.1, 0.1);
  const AlignedBuffer bias = testing::random_buffer(64, rng);
  const AlignedBuffer gamma = testing::random_buffer(64, rng, 0.5, 1.5);

  const Conv2dParams c3{3, 1, 1, Activation::relu, 0};
  const Conv2dParams c3s2{3, 2, 1, Activation::none, 0};
  const Conv2dParams c3_pixels{3, 1, 1, Activation::none, 0, GemmOrientation::pixels};
  const Conv2dParams c1{1, 1, 0, Activation::none, 0};
  const ConvTranspose2dParams up2{2, Activation::relu};
  const ConvTranspose2dParams up4{4, Activation::none};
  const LayerPlan p3 = plan_conv2d(c3, map, 64);
  const LayerPlan p3s2 = plan_conv2d(c3s2, map, 64);
  const LayerPlan p1 = plan_conv2d(c1, map, 64);
  const LayerPlan pu2 = plan_conv_transpose2d(up2, map, 64);
  const LayerPlan pu4 = plan_conv_transpose2d(up4, map, 32);
  const Shape points = Shape::matrix(5000, 64);
  const LayerPlan pl = plan_linear(Shape::matrix(5000, 9), 64);
  std::size_t scratch_floats = 0;
  const LayerPlan p3_pixels = plan_conv2d(c3_pixels, map, 64);
  for (const LayerPlan& p : {p3, p3s2, p3_pixels, p1, pu2, pu4, pl}) {
    ASSERT_EQ(p.status, Status::ok);
    scratch_floats = std::max(scratch_floats, p.scratch_floats);
  }
  AlignedBuffer scratch(scratch_floats);
  AlignedBuffer y3(p3.output.size());
  AlignedBuffer y3s2(p3s2.output.size());
  AlignedBuffer y1(p1.output.size());
  AlignedBuffer yu2(pu2.output.size());
  AlignedBuffer yu4(pu4.output.size());
  const AlignedBuffer pts_in = testing::random_buffer(5000 * 9, rng);
  const AlignedBuffer wl = testing::random_buffer(9 * 64, rng);
  AlignedBuffer pts(points.size());
  AlignedBuffer pts_bn(points.size());
  std::vector<std::int32_t> pillar_of_point(5000);
  for (std::size_t i = 0; i < pillar_of_point.size(); ++i) {
    pillar_of_point[i] = static_cast<std::int32_t>(i % 700);
  }
  const Shape pillar_shape = Shape::matrix(700, 64);
  AlignedBuffer pillar_features(pillar_shape.size());
  std::vector<std::int32_t> argmax(pillar_shape.size());
  std::vector<BevCoord> coords(700);
  for (std::size_t i = 0; i < coords.size(); ++i) {
    coords[i] = {0, static_cast<std::int32_t>(i / 37), static_cast<std::int32_t>(i % 37)};
  }
  AlignedBuffer canvas(map.size());
  std::vector<float> mean(64);
  std::vector<float> var(64);
  std::vector<float> scale(64);
  std::vector<float> shift(64);
  AlignedBuffer cat(map.size() * 2);
  const Shape cat_shape{1, 40, 37, 128};
  const ConstTensor in = testing::cview(x, map);
  const std::array<ConstTensor, 2> cat_inputs{in, testing::cview(y1, map)};
  const std::span<float> s = scratch.span();

  HeapCounts c;
  {
    CountHeapCalls scope;
    EXPECT_EQ(linear(testing::cview(pts_in, Shape::matrix(5000, 9)), {wl.span(), bias.span()},
                     testing::view(pts, points), s),
              Status::ok);
    EXPECT_EQ(batch_norm_train(testing::cview(pts, points), gamma.span(), bias.span(), 1e-3F,
                               testing::view(pts_bn, points), {mean, var}),
              Status::ok);
    EXPECT_EQ(fold_batch_norm(gamma.span(), bias.span(), mean, var, 1e-3F, scale, shift),
              Status::ok);
    EXPECT_EQ(batch_norm_inference(testing::cview(pts, points), scale, shift,
                                   testing::view(pts_bn, points), Activation::relu),
              Status::ok);
    EXPECT_EQ(relu(testing::cview(pts_bn, points), testing::view(pts_bn, points)), Status::ok);
    EXPECT_EQ(pillar_max(testing::cview(pts_bn, points), pillar_of_point,
                         testing::view(pillar_features, pillar_shape)),
              Status::ok);
    EXPECT_EQ(pillar_max(testing::cview(pts_bn, points), pillar_of_point,
                         testing::view(pillar_features, pillar_shape), argmax),
              Status::ok);
    EXPECT_EQ(scatter_to_bev(testing::cview(pillar_features, pillar_shape), coords,
                             testing::view(canvas, map)),
              Status::ok);
    EXPECT_EQ(conv2d(c3, in, {w3.span(), bias.span()}, testing::view(y3, p3.output), s),
              Status::ok);
    EXPECT_EQ(conv2d(c3s2, in, {w3.span(), {}}, testing::view(y3s2, p3s2.output), s), Status::ok);
    EXPECT_EQ(conv2d(c3_pixels, in, {w3.span(), bias.span()}, testing::view(y3, p3.output), s),
              Status::ok);
    EXPECT_EQ(conv2d(c1, in, {w1.span(), bias.span()}, testing::view(y1, p1.output), s),
              Status::ok);
    EXPECT_EQ(conv_transpose2d(up2, in, {wt.span().first(64 * 4 * 64), bias.span()},
                               testing::view(yu2, pu2.output), s),
              Status::ok);
    EXPECT_EQ(conv_transpose2d(up4, in, {wt.span(), {}}, testing::view(yu4, pu4.output), s),
              Status::ok);
    EXPECT_EQ(concat_channels(cat_inputs, testing::view(cat, cat_shape)), Status::ok);
    EXPECT_EQ(sigmoid(testing::cview(cat, cat_shape), testing::view(cat, cat_shape)), Status::ok);
    // Refusals allocate nothing either.
    EXPECT_EQ(conv2d(c3, in, {w3.span(), bias.span()}, testing::view(y3, p3.output), s.first(1)),
              Status::scratch_too_small);
    c = scope.counts();
  }
  EXPECT_EQ(c.allocations, 0U);
  EXPECT_EQ(c.frees, 0U);
  escape(cat.data());
}

}  // namespace
}  // namespace mixsup::nn
