#pragma once
// Finite-difference helpers for the backward tests. The loss is L = sum(R * Y) over a layer's
// output Y with a fixed random R, so the analytic gradient of L with respect to Y is R itself
// and every backward is checked against central differences of the float forward, summed in
// double. Relative error is taken over the whole gradient vector: ||a - n|| / max(||a||, ||n||).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/init.hpp"

namespace mixsup::train::test {

inline nn::AlignedBuffer random_buffer(std::size_t n, std::uint64_t seed, double lo = -1.0,
                                       double hi = 1.0) {
  nn::AlignedBuffer b(n);
  SeededRandom rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = static_cast<float>(lo + (hi - lo) * rng.uniform());
  }
  return b;
}

inline nn::Tensor view(nn::AlignedBuffer& b, nn::Shape s) {
  nn::Tensor t;
  if (nn::make_view(b.span(), s, t) != nn::Status::ok) {
    throw std::runtime_error("test view: bad buffer for shape");
  }
  return t;
}

inline nn::ConstTensor cview(const nn::AlignedBuffer& b, nn::Shape s) {
  nn::ConstTensor t;
  if (nn::make_view(b.span(), s, t) != nn::Status::ok) {
    throw std::runtime_error("test view: bad buffer for shape");
  }
  return t;
}

// Forward calls inside a loss lambda: a failure must stop the check, not skew it.
inline void ok(nn::Status s) {
  if (s != nn::Status::ok) {
    throw std::runtime_error("forward failed: " + std::string(nn::describe(s)));
  }
}

inline double dot(std::span<const float> r, std::span<const float> y) {
  double sum = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sum += static_cast<double>(r[i]) * y[i];
  }
  return sum;
}

// Central differences of loss() with respect to every element of x (x restored afterwards).
inline std::vector<double> numeric_gradient(std::span<float> x, const std::function<double()>& loss,
                                            float eps) {
  std::vector<double> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const float saved = x[i];
    x[i] = saved + eps;
    const double plus = loss();
    x[i] = saved - eps;
    const double minus = loss();
    x[i] = saved;
    // The actual step in float, not 2 eps: saved +- eps rounds.
    const double step = static_cast<double>(saved + eps) - static_cast<double>(saved - eps);
    g[i] = (plus - minus) / step;
  }
  return g;
}

inline double norm(std::span<const double> v) {
  double s = 0.0;
  for (const double x : v) {
    s += x * x;
  }
  return std::sqrt(s);
}

inline double relative_error(std::span<const float> analytic, std::span<const double> numeric) {
  double diff = 0.0;
  double na = 0.0;
  for (std::size_t i = 0; i < numeric.size(); ++i) {
    const double a = analytic[i];
    diff += (a - numeric[i]) * (a - numeric[i]);
    na += a * a;
  }
  const double denom = std::max({std::sqrt(na), norm(numeric), 1e-30});
  return std::sqrt(diff) / denom;
}

inline constexpr double kMaxRelativeError = 1e-3;

// Checks an analytic gradient of loss() with respect to x against central differences; the
// numeric gradient must be far from zero so a backward that writes nothing cannot pass.
inline void expect_gradient(std::span<const float> analytic, std::span<float> x,
                            const std::function<double()>& loss, float eps,
                            const std::string& what) {
  ASSERT_EQ(analytic.size(), x.size()) << what;
  const std::vector<double> numeric = numeric_gradient(x, loss, eps);
  EXPECT_GT(norm(numeric), 1e-2) << what;
  const double err = relative_error(analytic, numeric);
  EXPECT_LT(err, kMaxRelativeError) << what;
}

}  // namespace mixsup::train::test
