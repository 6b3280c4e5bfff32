// Convolutions against the naive double references, on odd sizes that do not fit any block:
// stride 2 on odd inputs, padding 0 and 1, channel counts 3, 5 and 64, im2col blocks that end
// mid-row, and bands of rows computed separately.

#include "mixsup/nn/conv.hpp"

#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/gemm.hpp"

#include "nn_reference.hpp"

namespace mixsup::nn {
namespace {

using testing::ConvCase;
using testing::Rng;

constexpr double kTolerance = 1e-4;

struct Case {
  ConvCase conv;
  Shape input;
  std::ptrdiff_t out_c;
  bool bias;
  Activation activation;
  std::ptrdiff_t block_pixels;  // 0: the default
};

std::string describe_case(const Case& c) {
  return "k" + std::to_string(c.conv.kernel) + " s" + std::to_string(c.conv.stride) + " p" +
         std::to_string(c.conv.pad) + " in " + std::to_string(c.input.n) + "x" +
         std::to_string(c.input.h) + "x" + std::to_string(c.input.w) + "x" +
         std::to_string(c.input.c) + " out_c " + std::to_string(c.out_c) + " block " +
         std::to_string(c.block_pixels);
}

void check_conv(const Case& c, std::uint32_t seed, GemmOrientation orientation) {
  SCOPED_TRACE(describe_case(c) +
               (orientation == GemmOrientation::pixels ? " along pixels" : " along channels"));
  Rng rng(seed);
  const Conv2dParams params{c.conv.kernel, c.conv.stride,  c.conv.pad,
                            c.activation,  c.block_pixels, orientation};
  const LayerPlan plan = plan_conv2d(params, c.input, c.out_c);
  ASSERT_EQ(plan.status, Status::ok);
  const AlignedBuffer in = testing::random_buffer(c.input.size(), rng);
  const auto depth = static_cast<std::size_t>(c.conv.kernel * c.conv.kernel * c.input.c);
  const AlignedBuffer w =
      testing::random_buffer(depth * static_cast<std::size_t>(c.out_c), rng, -0.2, 0.2);
  const AlignedBuffer b =
      testing::random_buffer(c.bias ? static_cast<std::size_t>(c.out_c) : 0, rng);
  AlignedBuffer out(plan.output.size());
  // NaN-filled: a pixel the kernel forgets to write fails the comparison.
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = std::numeric_limits<float>::quiet_NaN();
  }
  AlignedBuffer scratch(plan.scratch_floats);
  ASSERT_EQ(conv2d(params, testing::cview(in, c.input), {w.span(), b.span()},
                   testing::view(out, plan.output), scratch.span()),
            Status::ok);
  const std::vector<double> want = testing::conv_reference(
      in.span(), c.input, c.conv, w.span(), b.span(), c.out_c, c.activation == Activation::relu);
  EXPECT_LT(testing::relative_error(out.span(), want), kTolerance);
}

TEST(Conv2dTest, MatchesReferenceOnOddShapes) {
  const std::vector<Case> cases = {
      {{3, 1, 1}, {2, 13, 11, 3}, 5, true, Activation::none, 0},
      {{3, 1, 1}, {1, 13, 11, 5}, 64, false, Activation::relu, 0},
      {{3, 1, 1}, {1, 9, 7, 64}, 64, true, Activation::none, 0},
      {{3, 1, 1}, {1, 9, 7, 64}, 3, true, Activation::relu, 0},
      {{3, 2, 1}, {2, 13, 11, 5}, 64, true, Activation::none, 0},  // odd input, stride 2
      {{3, 2, 1}, {1, 15, 9, 64}, 5, false, Activation::relu, 0},
      {{3, 1, 0}, {1, 12, 10, 5}, 3, true, Activation::none, 0},  // valid padding
      {{3, 2, 0}, {1, 13, 11, 3}, 5, true, Activation::none, 0},
      {{1, 1, 0}, {2, 13, 11, 64}, 5, true, Activation::relu, 0},  // direct GEMM path
      {{1, 1, 0}, {1, 7, 5, 3}, 64, false, Activation::none, 0},
      {{1, 2, 0}, {1, 13, 11, 5}, 64, true, Activation::none, 0},  // strided 1x1 gathers
      {{1, 1, 0}, {1, 5, 5, 5}, 3, true, Activation::none, 7},     // direct, blocks mid-row
      {{3, 1, 1}, {2, 13, 11, 5}, 5, true, Activation::none, 7},   // blocks end mid-row
      {{3, 2, 1}, {2, 13, 11, 3}, 64, true, Activation::relu, 5},
      {{3, 1, 1}, {1, 40, 37, 64}, 32, true, Activation::relu, 0},  // several default blocks
  };
  std::uint32_t seed = 1;
  for (const Case& c : cases) {
    check_conv(c, seed, GemmOrientation::automatic);
    check_conv(c, seed++, GemmOrientation::pixels);
  }
}

TEST(Conv2dTest, OutputShapeFollowsStrideAndPadding) {
  const Conv2dParams s2{3, 2, 1, Activation::none, 0};
  EXPECT_EQ(plan_conv2d(s2, {1, 256, 256, 32}, 64).output, (Shape{1, 128, 128, 64}));
  EXPECT_EQ(plan_conv2d(s2, {3, 13, 11, 5}, 7).output, (Shape{3, 7, 6, 7}));
  const Conv2dParams valid{3, 1, 0, Activation::none, 0};
  EXPECT_EQ(plan_conv2d(valid, {1, 13, 11, 5}, 7).output, (Shape{1, 11, 9, 7}));
  EXPECT_EQ(plan_conv2d(valid, {1, 2, 11, 5}, 7).status, Status::shape_mismatch);
  EXPECT_EQ(plan_conv2d({0, 1, 0, Activation::none, 0}, {1, 4, 4, 1}, 1).status,
            Status::invalid_argument);
  EXPECT_EQ(plan_conv2d({3, 1, 3, Activation::none, 0}, {1, 4, 4, 1}, 1).status,
            Status::invalid_argument);
  // The 1x1 stride-1 path reads the input in place: its only scratch is Eigen's packing.
  const Conv2dParams one{1, 1, 0, Activation::none, 0};
  EXPECT_EQ(plan_conv2d(one, {1, 64, 64, 64}, 64).scratch_floats,
            gemm_blocking(64, 2048, 64).scratch_floats);
}

TEST(Conv2dTest, RowBandsTogetherEqualTheWholeMap) {
  Rng rng(40);
  const Shape in_shape{2, 17, 13, 5};
  const Conv2dParams params{3, 2, 1, Activation::relu, 16};
  const LayerPlan plan = plan_conv2d(params, in_shape, 6);
  ASSERT_EQ(plan.status, Status::ok);
  const AlignedBuffer in = testing::random_buffer(in_shape.size(), rng);
  const AlignedBuffer w = testing::random_buffer(9 * 5 * 6, rng);
  const AlignedBuffer b = testing::random_buffer(6, rng);
  AlignedBuffer whole(plan.output.size());
  AlignedBuffer banded(plan.output.size());
  AlignedBuffer scratch(plan.scratch_floats);
  const ConvWeights weights{w.span(), b.span()};
  ASSERT_EQ(conv2d(params, testing::cview(in, in_shape), weights, testing::view(whole, plan.output),
                   scratch.span()),
            Status::ok);
  const Tensor out = testing::view(banded, plan.output);
  ASSERT_EQ(conv2d_rows(params, testing::cview(in, in_shape), weights, out, scratch.span(), 0, 4),
            Status::ok);
  ASSERT_EQ(conv2d_rows(params, testing::cview(in, in_shape), weights, out, scratch.span(), 4, 9),
            Status::ok);
  for (std::size_t i = 0; i < whole.size(); ++i) {
    ASSERT_EQ(whole[i], banded[i]) << i;
  }
  EXPECT_EQ(conv2d_rows(params, testing::cview(in, in_shape), weights, out, scratch.span(), 5, 10),
            Status::invalid_argument);
}

TEST(Conv2dTest, RefusesBadBuffersWithStatus) {
  Rng rng(41);
  const Shape in_shape{1, 8, 8, 3};
  const Conv2dParams params{3, 1, 1, Activation::none, 0};
  const LayerPlan plan = plan_conv2d(params, in_shape, 4);
  AlignedBuffer in = testing::random_buffer(in_shape.size(), rng);
  const AlignedBuffer w = testing::random_buffer(9 * 3 * 4, rng);
  AlignedBuffer out(plan.output.size() + 16);
  AlignedBuffer scratch(plan.scratch_floats + 16);
  const ConstTensor x = testing::cview(in, in_shape);
  const Tensor y = testing::view(out, plan.output);
  const ConvWeights weights{w.span(), {}};
  EXPECT_EQ(conv2d(params, x, weights, y, scratch.span().first(plan.scratch_floats - 1)),
            Status::scratch_too_small);
  EXPECT_EQ(conv2d(params, x, weights, y, scratch.span().subspan(1)), Status::misaligned);
  EXPECT_EQ(conv2d(params, x, {w.span().first(w.size() - 1), {}}, y, scratch.span()),
            Status::shape_mismatch);
  EXPECT_EQ(conv2d(params, x, {w.span(), w.span().first(3)}, y, scratch.span()),
            Status::shape_mismatch);
  Tensor wrong;
  ASSERT_EQ(make_view(out.span(), {1, 8, 8, 5}, wrong), Status::buffer_too_small);
  ASSERT_EQ(make_view(out.span(), {1, 8, 7, 4}, wrong), Status::ok);
  EXPECT_EQ(conv2d(params, x, weights, wrong, scratch.span()), Status::shape_mismatch);
  // Writing the output over the input would read overwritten pixels.
  Tensor alias;
  ASSERT_EQ(make_view(in.span(), {1, 8, 8, 3}, alias), Status::ok);
  const LayerPlan same = plan_conv2d(params, in_shape, 3);
  AlignedBuffer scratch3(same.scratch_floats);
  const AlignedBuffer w3 = testing::random_buffer(9 * 3 * 3, rng);
  EXPECT_EQ(conv2d(params, x, {w3.span(), {}}, alias, scratch3.span()), Status::invalid_argument);
}

TEST(ConvTranspose2dTest, MatchesReferenceForStrides124) {
  struct TCase {
    int stride;
    Shape input;
    std::ptrdiff_t out_c;
    bool bias;
    Activation activation;
  };
  const std::vector<TCase> cases = {
      {2, {2, 5, 3, 5}, 3, true, Activation::none},
      {2, {1, 7, 9, 64}, 32, false, Activation::relu},
      {4, {1, 3, 5, 64}, 5, true, Activation::relu},
      {4, {2, 4, 3, 3}, 64, true, Activation::none},
      {1, {1, 6, 5, 5}, 7, true, Activation::none},
  };
  std::uint32_t seed = 60;
  for (const TCase& c : cases) {
    SCOPED_TRACE("stride " + std::to_string(c.stride) + " in_c " + std::to_string(c.input.c) +
                 " out_c " + std::to_string(c.out_c));
    Rng rng(seed++);
    const ConvTranspose2dParams params{c.stride, c.activation};
    const LayerPlan plan = plan_conv_transpose2d(params, c.input, c.out_c);
    ASSERT_EQ(plan.status, Status::ok);
    EXPECT_EQ(plan.output, (Shape{c.input.n, c.input.h * c.stride, c.input.w * c.stride, c.out_c}));
    const AlignedBuffer in = testing::random_buffer(c.input.size(), rng);
    const auto wn = static_cast<std::size_t>(c.input.c * c.stride * c.stride * c.out_c);
    const AlignedBuffer w = testing::random_buffer(wn, rng, -0.3, 0.3);
    const AlignedBuffer b =
        testing::random_buffer(c.bias ? static_cast<std::size_t>(c.out_c) : 0, rng);
    AlignedBuffer out(plan.output.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = std::numeric_limits<float>::quiet_NaN();
    }
    AlignedBuffer scratch(plan.scratch_floats);
    ASSERT_EQ(conv_transpose2d(params, testing::cview(in, c.input), {w.span(), b.span()},
                               testing::view(out, plan.output), scratch.span()),
              Status::ok);
    const std::vector<double> want =
        testing::conv_transpose_reference(in.span(), c.input, c.stride, w.span(), b.span(), c.out_c,
                                          c.activation == Activation::relu);
    EXPECT_LT(testing::relative_error(out.span(), want), kTolerance);
  }
}

TEST(ConvTranspose2dTest, RefusesBadBuffersWithStatus) {
  Rng rng(70);
  const Shape in_shape{1, 4, 4, 8};
  const ConvTranspose2dParams params{2, Activation::none};
  const LayerPlan plan = plan_conv_transpose2d(params, in_shape, 4);
  const AlignedBuffer in = testing::random_buffer(in_shape.size(), rng);
  const AlignedBuffer w = testing::random_buffer(8 * 4 * 4, rng);
  AlignedBuffer out(plan.output.size());
  AlignedBuffer scratch(plan.scratch_floats);
  const ConstTensor x = testing::cview(in, in_shape);
  const Tensor y = testing::view(out, plan.output);
  EXPECT_EQ(
      conv_transpose2d(params, x, {w.span(), {}}, y, scratch.span().first(plan.scratch_floats - 1)),
      Status::scratch_too_small);
  EXPECT_EQ(conv_transpose2d({4, Activation::none}, x, {w.span(), {}}, y, scratch.span()),
            Status::shape_mismatch);
  EXPECT_EQ(conv_transpose2d({0, Activation::none}, x, {w.span(), {}}, y, scratch.span()),
            Status::invalid_argument);
}

TEST(GemmTest, AccumulatesOntoCWithLeadingDimensions) {
  Rng rng(80);
  const std::ptrdiff_t m = 37;
  const std::ptrdiff_t n = 29;
  const std::ptrdiff_t k = 301;
  const std::ptrdiff_t lda = 41;
  const std::ptrdiff_t ldb = 305;
  const std::ptrdiff_t ldc = 40;
  const AlignedBuffer a = testing::random_buffer(static_cast<std::size_t>(lda * k), rng);
  const AlignedBuffer b = testing::random_buffer(static_cast<std::size_t>(ldb * n), rng);
  AlignedBuffer c = testing::random_buffer(static_cast<std::size_t>(ldc * n), rng);
  std::vector<double> want(c.size());
  for (std::ptrdiff_t j = 0; j < n; ++j) {
    for (std::ptrdiff_t i = 0; i < ldc; ++i) {
      double acc = c[static_cast<std::size_t>(j * ldc + i)];
      for (std::ptrdiff_t p = 0; i < m && p < k; ++p) {
        acc += static_cast<double>(a[static_cast<std::size_t>(p * lda + i)]) *
               static_cast<double>(b[static_cast<std::size_t>(j * ldb + p)]);
      }
      want[static_cast<std::size_t>(j * ldc + i)] = acc;  // rows >= m stay as they were
    }
  }
  AlignedBuffer scratch(gemm_blocking(m, n, k).scratch_floats);
  ASSERT_EQ(gemm_accumulate(m, n, k, a.data(), lda, b.data(), ldb, c.data(), ldc, scratch.span()),
            Status::ok);
  EXPECT_LT(testing::relative_error(c.span(), want), kTolerance);
  EXPECT_EQ(gemm_accumulate(m, n, k, a.data(), m - 1, b.data(), ldb, c.data(), ldc, scratch.span()),
            Status::invalid_argument);
}

}  // namespace
}  // namespace mixsup::nn
