#include "mixsup/nn/layers.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <Eigen/Core>

#include "mixsup/nn/gemm.hpp"

#include "detail.hpp"

namespace mixsup::nn {
namespace {

// Rows of a linear layer per GEMM call: keeps each output block in L2 for the epilogue.
constexpr std::ptrdiff_t kLinearBlockRows = 2048;
// Channels whose double accumulators live on the stack at once in batch_norm_train.
constexpr std::ptrdiff_t kStatChunk = 256;

using ArrayMatrixMap = Eigen::Map<Eigen::ArrayXXf>;
using ConstArrayMatrixMap = Eigen::Map<const Eigen::ArrayXXf>;
using ConstVectorMap = Eigen::Map<const Eigen::ArrayXf>;

// The same buffer, or two that do not touch: partial overlap would read written values.
template <typename A, typename B>
bool same_or_disjoint(std::span<A> a, std::span<B> b) noexcept {
  return static_cast<const void*>(a.data()) == static_cast<const void*>(b.data()) ||
         !detail::overlaps(a, b);
}

std::size_t channels(Shape s) noexcept {
  return static_cast<std::size_t>(s.c);
}

}  // namespace

LayerPlan plan_linear(Shape input, std::ptrdiff_t out_channels) noexcept {
  if (!input.valid() || input.c <= 0 || out_channels <= 0) {
    return {Status::invalid_argument, {}, 0};
  }
  const std::ptrdiff_t block = std::clamp<std::ptrdiff_t>(input.rows(), 1, kLinearBlockRows);
  return {Status::ok,
          {input.n, input.h, input.w, out_channels},
          gemm_blocking(out_channels, block, input.c).scratch_floats};
}

Status linear(ConstTensor input, ConvWeights weights, Tensor output, std::span<float> scratch,
              Activation activation) noexcept {
  const std::ptrdiff_t out_c = output.c();
  const LayerPlan plan = plan_linear(input.shape(), out_c);
  if (plan.status != Status::ok) {
    return plan.status;
  }
  const std::ptrdiff_t in_c = input.c();
  if (output.shape() != plan.output ||
      weights.weight.size() != static_cast<std::size_t>(in_c * out_c) ||
      (!weights.bias.empty() && weights.bias.size() != static_cast<std::size_t>(out_c))) {
    return Status::shape_mismatch;
  }
  if (detail::overlaps(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  if (scratch.size() < plan.scratch_floats) {
    return Status::scratch_too_small;
  }
  if (!is_aligned(scratch.data())) {
    return Status::misaligned;
  }
  const std::ptrdiff_t rows = input.rows();
  const std::ptrdiff_t block = std::clamp<std::ptrdiff_t>(rows, 1, kLinearBlockRows);
  const GemmBlocking gemm = gemm_blocking(out_c, block, in_c);
  for (std::ptrdiff_t r0 = 0; r0 < rows; r0 += block) {
    const std::ptrdiff_t count = std::min(block, rows - r0);
    float* out = output.data() + r0 * out_c;
    detail::fill_bias(out, count, out_c, weights.bias);
    const Status s = gemm_accumulate(out_c, count, in_c, weights.weight.data(), out_c,
                                     input.data() + r0 * in_c, in_c, out, out_c, gemm, scratch);
    if (s != Status::ok) {
      return s;
    }
    detail::apply_activation(activation, out, count * out_c);
  }
  return Status::ok;
}

Status batch_norm_train(ConstTensor input, std::span<const float> gamma,
                        std::span<const float> beta, float epsilon, Tensor output,
                        BatchNormStats stats) noexcept {
  const std::size_t c = channels(input.shape());
  if (output.shape() != input.shape() || gamma.size() != c || beta.size() != c ||
      stats.mean.size() != c || stats.var.size() != c) {
    return Status::shape_mismatch;
  }
  if (!(epsilon > 0.0F) || input.rows() == 0 || c == 0 ||
      !same_or_disjoint(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  const std::ptrdiff_t rows = input.rows();
  const auto cc = static_cast<std::ptrdiff_t>(c);
  std::array<double, kStatChunk> acc{};
  std::array<float, kStatChunk> mean{};
  std::array<float, kStatChunk> scale{};
  for (std::ptrdiff_t c0 = 0; c0 < cc; c0 += kStatChunk) {
    const std::ptrdiff_t width = std::min(kStatChunk, cc - c0);
    // Two passes in double: the variance around the mean, not E[x^2] - E[x]^2, which cancels
    // catastrophically when |mean| >> std.
    std::fill(acc.begin(), acc.end(), 0.0);
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const float* x = input.data() + r * cc + c0;
      for (std::ptrdiff_t j = 0; j < width; ++j) {
        acc[static_cast<std::size_t>(j)] += static_cast<double>(x[j]);
      }
    }
    std::array<double, kStatChunk> mean_d{};
    for (std::ptrdiff_t j = 0; j < width; ++j) {
      const auto u = static_cast<std::size_t>(j);
      mean_d[u] = acc[u] / static_cast<double>(rows);
      mean[u] = static_cast<float>(mean_d[u]);
      acc[u] = 0.0;
    }
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const float* x = input.data() + r * cc + c0;
      for (std::ptrdiff_t j = 0; j < width; ++j) {
        const double d = static_cast<double>(x[j]) - mean_d[static_cast<std::size_t>(j)];
        acc[static_cast<std::size_t>(j)] += d * d;
      }
    }
    for (std::ptrdiff_t j = 0; j < width; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const auto ch = static_cast<std::size_t>(c0 + j);
      const double var = acc[u] / static_cast<double>(rows);
      stats.mean[ch] = mean[u];
      stats.var[ch] = static_cast<float>(var);
      scale[u] = static_cast<float>(static_cast<double>(gamma[ch]) /
                                    std::sqrt(var + static_cast<double>(epsilon)));
    }
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const float* x = input.data() + r * cc + c0;
      float* y = output.data() + r * cc + c0;
      const float* b = beta.data() + c0;
      for (std::ptrdiff_t j = 0; j < width; ++j) {
        const auto u = static_cast<std::size_t>(j);
        y[j] = (x[j] - mean[u]) * scale[u] + b[j];
      }
    }
  }
  return Status::ok;
}

Status batch_norm_inference(ConstTensor input, std::span<const float> scale,
                            std::span<const float> shift, Tensor output,
                            Activation activation) noexcept {
  const std::size_t c = channels(input.shape());
  if (output.shape() != input.shape() || scale.size() != c || shift.size() != c) {
    return Status::shape_mismatch;
  }
  if (!same_or_disjoint(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  if (input.size() == 0) {
    return Status::ok;
  }
  const auto cc = static_cast<Eigen::Index>(c);
  const ConstArrayMatrixMap x(input.data(), cc, input.rows());
  ArrayMatrixMap y(output.data(), cc, input.rows());
  const ConstVectorMap s(scale.data(), cc);
  const ConstVectorMap t(shift.data(), cc);
  y = (x.colwise() * s).colwise() + t;
  detail::apply_activation(activation, output.data(), static_cast<std::ptrdiff_t>(output.size()));
  return Status::ok;
}

Status fold_batch_norm(std::span<const float> gamma, std::span<const float> beta,
                       std::span<const float> mean, std::span<const float> var, float epsilon,
                       std::span<float> scale, std::span<float> shift) noexcept {
  const std::size_t c = gamma.size();
  if (beta.size() != c || mean.size() != c || var.size() != c || scale.size() != c ||
      shift.size() != c) {
    return Status::shape_mismatch;
  }
  if (!(epsilon > 0.0F)) {
    return Status::invalid_argument;
  }
  for (std::size_t i = 0; i < c; ++i) {
    if (!(var[i] >= 0.0F)) {
      return Status::invalid_argument;
    }
  }
  for (std::size_t i = 0; i < c; ++i) {
    const double s = static_cast<double>(gamma[i]) /
                     std::sqrt(static_cast<double>(var[i]) + static_cast<double>(epsilon));
    scale[i] = static_cast<float>(s);
    shift[i] = static_cast<float>(static_cast<double>(beta[i]) - static_cast<double>(mean[i]) * s);
  }
  return Status::ok;
}

Status relu(ConstTensor input, Tensor output) noexcept {
  if (output.shape() != input.shape()) {
    return Status::shape_mismatch;
  }
  if (!same_or_disjoint(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  const auto n = static_cast<Eigen::Index>(input.size());
  detail::ArrayMap(output.data(), n) = detail::ConstArrayMap(input.data(), n).max(0.0F);
  return Status::ok;
}

Status sigmoid(ConstTensor input, Tensor output) noexcept {
  if (output.shape() != input.shape()) {
    return Status::shape_mismatch;
  }
  if (!same_or_disjoint(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  const auto n = static_cast<Eigen::Index>(input.size());
  // Eigen's float logistic is vectorised and saturates cleanly (exp(x) below -18, 1 above).
  detail::ArrayMap(output.data(), n) = detail::ConstArrayMap(input.data(), n).logistic();
  return Status::ok;
}

LayerPlan plan_concat_channels(std::span<const Shape> inputs) noexcept {
  if (inputs.empty()) {
    return {Status::invalid_argument, {}, 0};
  }
  Shape out = inputs[0];
  out.c = 0;
  for (const Shape& s : inputs) {
    if (!s.valid() || s.c <= 0) {
      return {Status::invalid_argument, {}, 0};
    }
    if (s.n != out.n || s.h != out.h || s.w != out.w) {
      return {Status::shape_mismatch, {}, 0};
    }
    out.c += s.c;
  }
  return {Status::ok, out, 0};
}

Status concat_channels(std::span<const ConstTensor> inputs, Tensor output) noexcept {
  constexpr std::size_t kMaxInputs = 16;
  if (inputs.empty() || inputs.size() > kMaxInputs) {
    return Status::invalid_argument;
  }
  std::array<Shape, kMaxInputs> shapes{};
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    shapes[i] = inputs[i].shape();
    if (detail::overlaps(inputs[i].span(), output.span())) {
      return Status::invalid_argument;
    }
  }
  const LayerPlan plan = plan_concat_channels(std::span<const Shape>(shapes.data(), inputs.size()));
  if (plan.status != Status::ok) {
    return plan.status;
  }
  if (output.shape() != plan.output) {
    return Status::shape_mismatch;
  }
  const std::ptrdiff_t out_c = output.c();
  const std::ptrdiff_t rows = output.rows();
  std::ptrdiff_t c0 = 0;
  for (const ConstTensor& in : inputs) {
    const std::ptrdiff_t c = in.c();
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      std::memcpy(output.data() + r * out_c + c0, in.data() + r * c,
                  static_cast<std::size_t>(c) * sizeof(float));
    }
    c0 += c;
  }
  return Status::ok;
}

}  // namespace mixsup::nn
