// A small network end to end: conv3x3 -> batch norm -> ReLU -> conv1x1 -> sigmoid -> sum of
// squares. The backward pass chains the layer backwards the way a trainer will; every
// parameter and the input are checked against central differences of a double-precision
// reference of the same network (float differences of a whole network are too noisy: the
// loss sums 70 sigmoid outputs and batch norm cancels most of a weight's effect), after the
// reference is shown to compute the float forward's loss.

#include <cmath>
#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/train/backward.hpp"

#include "grad_check.hpp"

namespace mixsup::train {
namespace {

using nn::AlignedBuffer;
using nn::Shape;
using test::cview;
using test::ok;
using test::random_buffer;
using test::view;

struct Net {
  static constexpr std::ptrdiff_t kIn = 3;
  static constexpr std::ptrdiff_t kMid = 4;
  static constexpr std::ptrdiff_t kOut = 2;
  static constexpr float kBnEps = 1e-3F;
  Shape in_s{2, 5, 7, kIn};
  Shape mid_s{2, 5, 7, kMid};
  Shape out_s{2, 5, 7, kOut};
  nn::Conv2dParams c1{};  // 3x3, stride 1, pad 1
  nn::Conv2dParams c2{1, 1, 0};
  AlignedBuffer x = random_buffer(in_s.size(), 31);
  AlignedBuffer w1 = random_buffer(9 * kIn * kMid, 32, -0.5, 0.5);
  AlignedBuffer gamma = random_buffer(kMid, 33, 0.5, 1.5);
  AlignedBuffer beta = random_buffer(kMid, 34, -0.5, 0.5);
  AlignedBuffer w2 = random_buffer(kMid * kOut, 35);
  AlignedBuffer b2 = random_buffer(kOut, 36);
  // Activations the backward needs.
  AlignedBuffer a1{mid_s.size()};  // conv1 output (BN input)
  AlignedBuffer a2{mid_s.size()};  // ReLU(BN) output (conv2 input)
  AlignedBuffer y{out_s.size()};   // sigmoid output
  AlignedBuffer mean{kMid};
  AlignedBuffer var{kMid};
  AlignedBuffer scratch{std::max(nn::plan_conv2d(c1, in_s, kMid).scratch_floats,
                                 nn::plan_conv2d(c2, mid_s, kOut).scratch_floats)};

  double forward() {
    ok(nn::conv2d(c1, cview(x, in_s), {w1.span(), {}}, view(a1, mid_s), scratch.span()));
    ok(nn::batch_norm_train(cview(a1, mid_s), gamma.span(), beta.span(), kBnEps, view(a2, mid_s),
                            {mean.span(), var.span()}));
    ok(nn::relu(cview(a2, mid_s), view(a2, mid_s)));
    ok(nn::conv2d(c2, cview(a2, mid_s), {w2.span(), b2.span()}, view(y, out_s), scratch.span()));
    ok(nn::sigmoid(cview(y, out_s), view(y, out_s)));
    double loss = 0.0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      loss += static_cast<double>(y[i]) * y[i];
    }
    return loss;
  }
};

// The same network in double, naive loops, parameters read from the float buffers.
struct Reference {
  const Net& net;

  std::vector<double> conv(const nn::Conv2dParams& p, const std::vector<double>& in, Shape s,
                           const std::vector<double>& w, const std::vector<double>& b,
                           std::ptrdiff_t out_c) const {
    const std::ptrdiff_t ho = (s.h + 2 * p.pad - p.kernel) / p.stride + 1;
    const std::ptrdiff_t wo = (s.w + 2 * p.pad - p.kernel) / p.stride + 1;
    std::vector<double> out(static_cast<std::size_t>(s.n * ho * wo * out_c), 0.0);
    for (std::ptrdiff_t n = 0; n < s.n; ++n) {
      for (std::ptrdiff_t y = 0; y < ho; ++y) {
        for (std::ptrdiff_t x = 0; x < wo; ++x) {
          for (std::ptrdiff_t oc = 0; oc < out_c; ++oc) {
            double acc = b.empty() ? 0.0 : b[static_cast<std::size_t>(oc)];
            for (std::ptrdiff_t ky = 0; ky < p.kernel; ++ky) {
              for (std::ptrdiff_t kx = 0; kx < p.kernel; ++kx) {
                const std::ptrdiff_t iy = y * p.stride - p.pad + ky;
                const std::ptrdiff_t ix = x * p.stride - p.pad + kx;
                if (iy < 0 || iy >= s.h || ix < 0 || ix >= s.w) {
                  continue;
                }
                for (std::ptrdiff_t ic = 0; ic < s.c; ++ic) {
                  acc +=
                      in[static_cast<std::size_t>(((n * s.h + iy) * s.w + ix) * s.c + ic)] *
                      w[static_cast<std::size_t>(((ky * p.kernel + kx) * s.c + ic) * out_c + oc)];
                }
              }
            }
            out[static_cast<std::size_t>(((n * ho + y) * wo + x) * out_c + oc)] = acc;
          }
        }
      }
    }
    return out;
  }

  static std::vector<double> to_double(const AlignedBuffer& b) {
    return {b.data(), b.data() + b.size()};
  }

  // Loss with one parameter tensor replaced by a double copy (the one being differentiated).
  double loss(const std::vector<double>& x, const std::vector<double>& w1,
              const std::vector<double>& gamma, const std::vector<double>& beta,
              const std::vector<double>& w2, const std::vector<double>& b2) const {
    std::vector<double> a = conv(net.c1, x, net.in_s, w1, {}, Net::kMid);
    const std::ptrdiff_t rows = net.mid_s.rows();
    for (std::ptrdiff_t ch = 0; ch < Net::kMid; ++ch) {
      double mean = 0.0;
      for (std::ptrdiff_t r = 0; r < rows; ++r) {
        mean += a[static_cast<std::size_t>(r * Net::kMid + ch)];
      }
      mean /= static_cast<double>(rows);
      double var = 0.0;
      for (std::ptrdiff_t r = 0; r < rows; ++r) {
        const double d = a[static_cast<std::size_t>(r * Net::kMid + ch)] - mean;
        var += d * d;
      }
      var /= static_cast<double>(rows);
      const double inv = 1.0 / std::sqrt(var + static_cast<double>(Net::kBnEps));
      const auto c = static_cast<std::size_t>(ch);
      for (std::ptrdiff_t r = 0; r < rows; ++r) {
        double& v = a[static_cast<std::size_t>(r * Net::kMid + ch)];
        v = std::max(0.0, (v - mean) * inv * gamma[c] + beta[c]);
      }
    }
    const std::vector<double> z = conv(net.c2, a, net.mid_s, w2, b2, Net::kOut);
    double loss = 0.0;
    for (const double v : z) {
      const double y = 1.0 / (1.0 + std::exp(-v));
      loss += y * y;
    }
    return loss;
  }
};

// Central differences (step h) of the reference with respect to each element of `param`.
template <typename LossOf>
std::vector<double> reference_gradient(std::vector<double> param, LossOf loss_of, double h) {
  std::vector<double> g(param.size());
  for (std::size_t i = 0; i < param.size(); ++i) {
    const double saved = param[i];
    param[i] = saved + h;
    const double plus = loss_of(param);
    param[i] = saved - h;
    const double minus = loss_of(param);
    param[i] = saved;
    g[i] = (plus - minus) / (2.0 * h);
  }
  return g;
}

void expect_close(std::span<const float> analytic, const std::vector<double>& numeric,
                  const char* what) {
  EXPECT_GT(test::norm(numeric), 1e-3) << what;
  EXPECT_LT(test::relative_error(analytic, numeric), test::kMaxRelativeError) << what;
}

TEST(ComposedNetwork, ChainedBackwardMatchesFiniteDifferences) {
  Net net;
  static_cast<void>(net.forward());
  AlignedBuffer dy(net.out_s.size());
  for (std::size_t i = 0; i < dy.size(); ++i) {
    dy[i] = 2.0F * net.y[i];
  }
  AlignedBuffer dw1(net.w1.size());
  AlignedBuffer dgamma(Net::kMid);
  AlignedBuffer dbeta(Net::kMid);
  AlignedBuffer dw2(net.w2.size());
  AlignedBuffer db2(Net::kOut);
  AlignedBuffer dx(net.in_s.size());
  AlignedBuffer dmid(net.mid_s.size());
  sigmoid_backward(cview(net.y, net.out_s), cview(dy, net.out_s), view(dy, net.out_s));
  conv2d_backward(net.c2, cview(net.a2, net.mid_s), net.w2.span(), cview(dy, net.out_s),
                  view(dmid, net.mid_s), dw2.span(), db2.span());
  relu_backward(cview(net.a2, net.mid_s), cview(dmid, net.mid_s), view(dmid, net.mid_s));
  batch_norm_backward(cview(net.a1, net.mid_s), net.gamma.span(), net.mean.span(), net.var.span(),
                      Net::kBnEps, cview(dmid, net.mid_s), view(dmid, net.mid_s), dgamma.span(),
                      dbeta.span());
  conv2d_backward(net.c1, cview(net.x, net.in_s), net.w1.span(), cview(dmid, net.mid_s),
                  view(dx, net.in_s), dw1.span(), {});

  const Reference ref{net};
  using V = std::vector<double>;
  const V x = Reference::to_double(net.x);
  const V w1 = Reference::to_double(net.w1);
  const V gamma = Reference::to_double(net.gamma);
  const V beta = Reference::to_double(net.beta);
  const V w2 = Reference::to_double(net.w2);
  const V b2 = Reference::to_double(net.b2);
  const double float_loss = net.forward();
  ASSERT_NEAR(ref.loss(x, w1, gamma, beta, w2, b2), float_loss, 1e-5 * float_loss);

  // 1e-5 in double: truncation ~1e-10, rounding ~1e-11, and no pre-ReLU value of this seed
  // lies that close to zero.
  constexpr double kH = 1e-5;
  expect_close(dx.span(),
               reference_gradient(
                   x, [&](const V& p) { return ref.loss(p, w1, gamma, beta, w2, b2); }, kH),
               "input");
  expect_close(dw1.span(),
               reference_gradient(
                   w1, [&](const V& p) { return ref.loss(x, p, gamma, beta, w2, b2); }, kH),
               "conv3x3 weight");
  expect_close(dgamma.span(),
               reference_gradient(
                   gamma, [&](const V& p) { return ref.loss(x, w1, p, beta, w2, b2); }, kH),
               "bn gamma");
  expect_close(dbeta.span(),
               reference_gradient(
                   beta, [&](const V& p) { return ref.loss(x, w1, gamma, p, w2, b2); }, kH),
               "bn beta");
  expect_close(dw2.span(),
               reference_gradient(
                   w2, [&](const V& p) { return ref.loss(x, w1, gamma, beta, p, b2); }, kH),
               "conv1x1 weight");
  expect_close(db2.span(),
               reference_gradient(
                   b2, [&](const V& p) { return ref.loss(x, w1, gamma, beta, w2, p); }, kH),
               "conv1x1 bias");
}

}  // namespace
}  // namespace mixsup::train
