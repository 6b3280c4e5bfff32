#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "mixsup/train/backward.hpp"

#include "check.hpp"

namespace mixsup::train {
namespace {

// A [rows, c] tensor is a column-major c x rows matrix (channels fastest).
using ConstMat = Eigen::Map<const Eigen::MatrixXf>;
using Mat = Eigen::Map<Eigen::MatrixXf>;

}  // namespace

void linear_backward(nn::ConstTensor input, std::span<const float> weight, nn::ConstTensor grad_out,
                     nn::Tensor grad_in, std::span<float> grad_weight, std::span<float> grad_bias) {
  constexpr std::string_view kLayer = "linear_backward";
  const std::ptrdiff_t rows = input.rows();
  const std::ptrdiff_t in_c = input.c();
  const std::ptrdiff_t out_c = grad_out.c();
  detail::require_shape(kLayer, "grad_out", grad_out.shape(),
                        nn::plan_linear(input.shape(), out_c).output);
  detail::require_size(kLayer, "weight", weight.size(), static_cast<std::size_t>(in_c * out_c));
  // W [in_c][out_c] is the column-major out_c x in_c matrix Wc; forward: Y = Wc X.
  const ConstMat w(weight.data(), out_c, in_c);
  const ConstMat x(input.data(), in_c, rows);
  const ConstMat g(grad_out.data(), out_c, rows);
  if (!detail::is_empty_view(grad_in)) {
    detail::require_shape(kLayer, "grad_in", grad_in.shape(), input.shape());
    Mat(grad_in.data(), in_c, rows).noalias() = w.transpose() * g;
  }
  if (detail::wanted(kLayer, "grad_weight", grad_weight.size(), weight.size())) {
    Mat(grad_weight.data(), out_c, in_c).noalias() += g * x.transpose();
  }
  if (detail::wanted(kLayer, "grad_bias", grad_bias.size(), static_cast<std::size_t>(out_c))) {
    Eigen::Map<Eigen::VectorXf>(grad_bias.data(), out_c) += g.rowwise().sum();
  }
}

void relu_backward(nn::ConstTensor output, nn::ConstTensor grad_out, nn::Tensor grad_in) {
  constexpr std::string_view kLayer = "relu_backward";
  detail::require_shape(kLayer, "grad_out", grad_out.shape(), output.shape());
  detail::require_shape(kLayer, "grad_in", grad_in.shape(), output.shape());
  const std::size_t n = output.size();
  for (std::size_t i = 0; i < n; ++i) {
    grad_in.data()[i] = output.data()[i] > 0.0F ? grad_out.data()[i] : 0.0F;
  }
}

void sigmoid_backward(nn::ConstTensor output, nn::ConstTensor grad_out, nn::Tensor grad_in) {
  constexpr std::string_view kLayer = "sigmoid_backward";
  detail::require_shape(kLayer, "grad_out", grad_out.shape(), output.shape());
  detail::require_shape(kLayer, "grad_in", grad_in.shape(), output.shape());
  const std::size_t n = output.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float y = output.data()[i];
    grad_in.data()[i] = grad_out.data()[i] * y * (1.0F - y);
  }
}

void batch_norm_backward(nn::ConstTensor input, std::span<const float> gamma,
                         std::span<const float> mean, std::span<const float> var, float epsilon,
                         nn::ConstTensor grad_out, nn::Tensor grad_in, std::span<float> grad_gamma,
                         std::span<float> grad_beta) {
  constexpr std::string_view kLayer = "batch_norm_backward";
  const std::ptrdiff_t rows = input.rows();
  const std::ptrdiff_t c = input.c();
  const auto cs = static_cast<std::size_t>(c);
  detail::require_shape(kLayer, "grad_out", grad_out.shape(), input.shape());
  detail::require_size(kLayer, "gamma", gamma.size(), cs);
  detail::require_size(kLayer, "mean", mean.size(), cs);
  detail::require_size(kLayer, "var", var.size(), cs);
  if (rows < 1 || !(epsilon > 0.0F)) {
    throw TrainError("batch_norm_backward: needs rows >= 1 and epsilon > 0 (rows " +
                     std::to_string(rows) + ", epsilon " + std::to_string(epsilon) + ")");
  }
  std::vector<double> inv_std(cs);
  for (std::size_t ch = 0; ch < cs; ++ch) {
    inv_std[ch] = 1.0 / std::sqrt(static_cast<double>(var[ch]) + static_cast<double>(epsilon));
  }
  // Pass 1: per-channel sums of g and g * x-hat.
  std::vector<double> sum_g(cs, 0.0);
  std::vector<double> sum_gx(cs, 0.0);
  for (std::ptrdiff_t r = 0; r < rows; ++r) {
    const float* x = input.data() + r * c;
    const float* g = grad_out.data() + r * c;
    for (std::size_t ch = 0; ch < cs; ++ch) {
      const double xh = (static_cast<double>(x[ch]) - mean[ch]) * inv_std[ch];
      sum_g[ch] += g[ch];
      sum_gx[ch] += static_cast<double>(g[ch]) * xh;
    }
  }
  if (detail::wanted(kLayer, "grad_gamma", grad_gamma.size(), cs)) {
    for (std::size_t ch = 0; ch < cs; ++ch) {
      grad_gamma[ch] += static_cast<float>(sum_gx[ch]);
    }
  }
  if (detail::wanted(kLayer, "grad_beta", grad_beta.size(), cs)) {
    for (std::size_t ch = 0; ch < cs; ++ch) {
      grad_beta[ch] += static_cast<float>(sum_g[ch]);
    }
  }
  if (detail::is_empty_view(grad_in)) {
    return;
  }
  detail::require_shape(kLayer, "grad_in", grad_in.shape(), input.shape());
  // Pass 2. grad_in may alias grad_out: each element is read before it is written.
  const double m = static_cast<double>(rows);
  for (std::ptrdiff_t r = 0; r < rows; ++r) {
    const float* x = input.data() + r * c;
    const float* g = grad_out.data() + r * c;
    float* dx = grad_in.data() + r * c;
    for (std::size_t ch = 0; ch < cs; ++ch) {
      const double xh = (static_cast<double>(x[ch]) - mean[ch]) * inv_std[ch];
      const double d = static_cast<double>(gamma[ch]) * inv_std[ch] *
                       (static_cast<double>(g[ch]) - sum_g[ch] / m - xh * sum_gx[ch] / m);
      dx[ch] = static_cast<float>(d);
    }
  }
}

void concat_channels_backward(nn::ConstTensor grad_out, std::span<const nn::Tensor> grad_inputs) {
  constexpr std::string_view kLayer = "concat_channels_backward";
  const nn::Shape out = grad_out.shape();
  std::ptrdiff_t total = 0;
  for (const nn::Tensor& gi : grad_inputs) {
    const nn::Shape s = gi.shape();
    detail::require_shape(kLayer, "grad_inputs entry", s, nn::Shape{out.n, out.h, out.w, s.c});
    total += s.c;
  }
  if (total != out.c) {
    throw TrainError("concat_channels_backward: inputs hold " + std::to_string(total) +
                     " channels, grad_out has " + std::to_string(out.c));
  }
  const std::ptrdiff_t rows = out.rows();
  std::ptrdiff_t c0 = 0;
  for (const nn::Tensor& gi : grad_inputs) {
    const std::ptrdiff_t c = gi.c();
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const float* src = grad_out.data() + r * out.c + c0;
      float* dst = gi.data() + r * c;
      for (std::ptrdiff_t ch = 0; ch < c; ++ch) {
        dst[ch] = src[ch];
      }
    }
    c0 += c;
  }
}

}  // namespace mixsup::train
