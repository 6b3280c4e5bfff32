// Export folds batch norm into the layer before it: the folded layer's forward must equal the
// layer's forward followed by inference batch norm (docs/design.md "Contracts": Frozen weights),
// using the one forward of models/nn, also after a trip through the weights file.

#include "mixsup/weights/fold.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/weights/reader.hpp"
#include "mixsup/weights/writer.hpp"

#include "sample.hpp"

namespace mixsup::weights {
namespace {

using nn::AlignedBuffer;
using nn::ConstTensor;
using nn::Shape;
using nn::Status;
using nn::Tensor;

Tensor view(AlignedBuffer& b, Shape s) {
  Tensor t;
  EXPECT_EQ(nn::make_view(b.span(), s, t), Status::ok);
  return t;
}

ConstTensor cview(const AlignedBuffer& b, Shape s) {
  ConstTensor t;
  EXPECT_EQ(nn::make_view(b.span(), s, t), Status::ok);
  return t;
}

AlignedBuffer random_buffer(std::size_t n, std::uint32_t seed, float lo, float hi) {
  const std::vector<float> v = testing::random_floats(n, seed, lo, hi);
  AlignedBuffer b(n);
  std::copy(v.begin(), v.end(), b.data());
  return b;
}

// Running statistics far from identity, so that a fold that forgot a term fails loudly.
struct Bn {
  std::vector<float> gamma, beta, mean, var;
  float eps = 1e-3F;
  explicit Bn(std::size_t c, std::uint32_t seed)
      : gamma(testing::random_floats(c, seed, 0.3F, 2.5F)),
        beta(testing::random_floats(c, seed + 1, -1.5F, 1.5F)),
        mean(testing::random_floats(c, seed + 2, -2.0F, 2.0F)),
        var(testing::random_floats(c, seed + 3, 0.05F, 4.0F)) {}
  [[nodiscard]] BatchNormParams params() const { return {gamma, beta, mean, var, eps}; }
};

float max_abs_diff(std::span<const float> a, std::span<const float> b) {
  float m = 0.0F;
  for (std::size_t i = 0; i < a.size(); ++i) {
    m = std::max(m, std::abs(a[i] - b[i]));
  }
  return m;
}

// Reference: layer (with its own bias or none) -> batch_norm_inference(scale, shift) -> act.
void apply_bn(const Bn& bn, Tensor t, nn::Activation act) {
  const std::size_t c = bn.gamma.size();
  std::vector<float> scale(c), shift(c);
  ASSERT_EQ(nn::fold_batch_norm(bn.gamma, bn.beta, bn.mean, bn.var, bn.eps, scale, shift),
            Status::ok);
  ASSERT_EQ(nn::batch_norm_inference(t, scale, shift, t, act), Status::ok);
}

struct ConvCase {
  Shape input;
  std::ptrdiff_t out_c;
  int kernel, stride, pad;
  bool has_bias;
  nn::Activation act;
};

class WeightsFoldConv : public ::testing::TestWithParam<ConvCase> {};

TEST_P(WeightsFoldConv, FoldedConvEqualsConvThenBatchNorm) {
  const ConvCase k = GetParam();
  const std::size_t in_c = static_cast<std::size_t>(k.input.c);
  const std::size_t out_c = static_cast<std::size_t>(k.out_c);
  const std::size_t kk = static_cast<std::size_t>(k.kernel * k.kernel);
  const AlignedBuffer in = random_buffer(k.input.size(), 1, -2.0F, 2.0F);
  const AlignedBuffer w = random_buffer(kk * in_c * out_c, 2, -0.5F, 0.5F);
  const AlignedBuffer bias = random_buffer(k.has_bias ? out_c : 0, 3, -1.0F, 1.0F);
  const Bn bn(out_c, 10);

  nn::Conv2dParams raw{k.kernel, k.stride, k.pad, nn::Activation::none};
  const nn::LayerPlan plan = nn::plan_conv2d(raw, k.input, k.out_c);
  ASSERT_EQ(plan.status, Status::ok);
  AlignedBuffer scratch(plan.scratch_floats);
  AlignedBuffer reference(plan.output.size());
  ASSERT_EQ(nn::conv2d(raw, cview(in, k.input), {w.span(), bias.span()},
                       view(reference, plan.output), scratch.span()),
            Status::ok);
  AlignedBuffer unnormalised(plan.output.size());
  std::copy(reference.data(), reference.data() + reference.size(), unnormalised.data());
  apply_bn(bn, view(reference, plan.output), k.act);

  AlignedBuffer folded_w(w.size());
  std::copy(w.data(), w.data() + w.size(), folded_w.data());
  AlignedBuffer folded_b(out_c);
  const Error e = fold_batch_norm_into(folded_w.span(), bias.span(), bn.params(), folded_b.span());
  ASSERT_TRUE(e.ok()) << e.message();
  nn::Conv2dParams fused = raw;
  fused.activation = k.act;
  AlignedBuffer folded(plan.output.size());
  ASSERT_EQ(nn::conv2d(fused, cview(in, k.input), {folded_w.span(), folded_b.span()},
                       view(folded, plan.output), scratch.span()),
            Status::ok);

  EXPECT_LT(max_abs_diff(reference.span(), folded.span()), 1e-5F);
  // Positive control: batch norm changes the output far beyond the tolerance.
  EXPECT_GT(max_abs_diff(reference.span(), unnormalised.span()), 0.1F);
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, WeightsFoldConv,
    ::testing::Values(ConvCase{{2, 9, 11, 5}, 8, 3, 1, 1, false, nn::Activation::none},
                      ConvCase{{1, 12, 10, 16}, 24, 3, 2, 1, true, nn::Activation::relu},
                      ConvCase{{2, 7, 6, 12}, 6, 1, 1, 0, true, nn::Activation::none}),
    [](const ::testing::TestParamInfo<ConvCase>& param_info) {
      const ConvCase& k = param_info.param;
      return "k" + std::to_string(k.kernel) + "s" + std::to_string(k.stride) +
             (k.has_bias ? "_bias" : "_nobias") + (k.act == nn::Activation::relu ? "_relu" : "");
    });

TEST(WeightsFold, FoldedLinearEqualsLinearThenBatchNorm) {
  const Shape in_shape = Shape::matrix(37, 9);
  const std::ptrdiff_t out_c = 64;
  const AlignedBuffer in = random_buffer(in_shape.size(), 4, -3.0F, 3.0F);
  const AlignedBuffer w = random_buffer(9 * 64, 5, -0.6F, 0.6F);
  const Bn bn(64, 20);
  const nn::LayerPlan plan = nn::plan_linear(in_shape, out_c);
  ASSERT_EQ(plan.status, Status::ok);
  AlignedBuffer scratch(plan.scratch_floats);
  AlignedBuffer reference(plan.output.size());
  ASSERT_EQ(
      nn::linear(cview(in, in_shape), {w.span(), {}}, view(reference, plan.output), scratch.span()),
      Status::ok);
  apply_bn(bn, view(reference, plan.output), nn::Activation::relu);

  AlignedBuffer folded_w(w.size());
  std::copy(w.data(), w.data() + w.size(), folded_w.data());
  AlignedBuffer folded_b(64);
  ASSERT_TRUE(fold_batch_norm_into(folded_w.span(), {}, bn.params(), folded_b.span()).ok());
  AlignedBuffer folded(plan.output.size());
  ASSERT_EQ(nn::linear(cview(in, in_shape), {folded_w.span(), folded_b.span()},
                       view(folded, plan.output), scratch.span(), nn::Activation::relu),
            Status::ok);
  EXPECT_LT(max_abs_diff(reference.span(), folded.span()), 1e-5F);
}

TEST(WeightsFold, FoldedTransposedConvEqualsItThenBatchNorm) {
  const Shape in_shape{1, 5, 4, 8};
  const nn::ConvTranspose2dParams params{2, nn::Activation::none};
  const AlignedBuffer in = random_buffer(in_shape.size(), 6, -2.0F, 2.0F);
  const AlignedBuffer w = random_buffer(8 * 2 * 2 * 6, 7, -0.5F, 0.5F);
  const AlignedBuffer bias = random_buffer(6, 8, -1.0F, 1.0F);
  const Bn bn(6, 30);
  const nn::LayerPlan plan = nn::plan_conv_transpose2d(params, in_shape, 6);
  ASSERT_EQ(plan.status, Status::ok);
  AlignedBuffer scratch(plan.scratch_floats);
  AlignedBuffer reference(plan.output.size());
  ASSERT_EQ(nn::conv_transpose2d(params, cview(in, in_shape), {w.span(), bias.span()},
                                 view(reference, plan.output), scratch.span()),
            Status::ok);
  apply_bn(bn, view(reference, plan.output), nn::Activation::none);
  AlignedBuffer folded_w(w.size());
  std::copy(w.data(), w.data() + w.size(), folded_w.data());
  AlignedBuffer folded_b(6);
  ASSERT_TRUE(
      fold_batch_norm_into(folded_w.span(), bias.span(), bn.params(), folded_b.span()).ok());
  AlignedBuffer folded(plan.output.size());
  ASSERT_EQ(nn::conv_transpose2d(params, cview(in, in_shape), {folded_w.span(), folded_b.span()},
                                 view(folded, plan.output), scratch.span()),
            Status::ok);
  EXPECT_LT(max_abs_diff(reference.span(), folded.span()), 1e-5F);
}

// Export path end to end: fold, write, load through mmap, run the conv on the mapped tensors.
TEST(WeightsFold, ForwardOnExportedFileEqualsForwardBeforeExport) {
  const Shape in_shape{1, 8, 8, 4};
  const AlignedBuffer in = random_buffer(in_shape.size(), 9, -2.0F, 2.0F);
  AlignedBuffer w = random_buffer(3 * 3 * 4 * 16, 11, -0.5F, 0.5F);
  const Bn bn(16, 40);
  const nn::Conv2dParams params{3, 1, 1, nn::Activation::relu};
  const nn::LayerPlan plan = nn::plan_conv2d(params, in_shape, 16);
  AlignedBuffer scratch(plan.scratch_floats);
  AlignedBuffer reference(plan.output.size());
  nn::Conv2dParams raw = params;
  raw.activation = nn::Activation::none;
  ASSERT_EQ(nn::conv2d(raw, cview(in, in_shape), {w.span(), {}}, view(reference, plan.output),
                       scratch.span()),
            Status::ok);
  apply_bn(bn, view(reference, plan.output), nn::Activation::relu);

  AlignedBuffer b(16);
  ASSERT_TRUE(fold_batch_norm_into(w.span(), {}, bn.params(), b.span()).ok());
  const testing::ScratchDir dir("fold");
  const std::vector<TensorSource> tensors = {{"backbone.0.weight", {3, 3, 4, 16}, w.span()},
                                             {"backbone.0.bias", {16}, b.span()}};
  ASSERT_TRUE(
      write_weights(dir.path() / "folded.mxw", "toy", R"({"bn_folded":true})", tensors).ok());
  WeightsFile file;
  const Expectation expected{"toy",
                             {{"backbone.0.weight", {3, 3, 4, 16}}, {"backbone.0.bias", {16}}}};
  const Error e = load_weights(dir.path() / "folded.mxw", expected, file);
  ASSERT_TRUE(e.ok()) << e.message();
  AlignedBuffer out(plan.output.size());
  ASSERT_EQ(
      nn::conv2d(params, cview(in, in_shape),
                 {file.find("backbone.0.weight")->floats(), file.find("backbone.0.bias")->floats()},
                 view(out, plan.output), scratch.span()),
      Status::ok);
  EXPECT_LT(max_abs_diff(reference.span(), out.span()), 1e-5F);
}

TEST(WeightsFold, RefusesInconsistentInput) {
  const Bn bn(4, 50);
  std::vector<float> w(12, 1.0F);
  std::vector<float> b(4);
  EXPECT_TRUE(fold_batch_norm_into(w, {}, bn.params(), b).ok());
  std::vector<float> odd(10, 1.0F);
  Error e = fold_batch_norm_into(odd, {}, bn.params(), b);
  EXPECT_EQ(e.code(), ErrorCode::invalid_argument);
  EXPECT_NE(e.message().find("not a multiple of out_c 4"), std::string::npos) << e.message();
  std::vector<float> short_bias(3);
  e = fold_batch_norm_into(w, {}, bn.params(), short_bias);
  EXPECT_NE(e.message().find("bias must have out_c"), std::string::npos) << e.message();
  Bn negative = bn;
  negative.var[2] = -0.5F;
  e = fold_batch_norm_into(w, {}, negative.params(), b);
  EXPECT_NE(e.message().find("channel 2 is negative"), std::string::npos) << e.message();
  Bn zero_eps = bn;
  zero_eps.eps = 0.0F;
  e = fold_batch_norm_into(w, {}, zero_eps.params(), b);
  EXPECT_NE(e.message().find("epsilon"), std::string::npos) << e.message();
}

}  // namespace
}  // namespace mixsup::weights
