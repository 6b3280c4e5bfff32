#pragma once
// The scalar pieces of both families' losses (loss.cpp: CenterPoint's, anchor_loss.cpp:
// SECOND's), in one place so the two cannot drift apart.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "mixsup/train/assign/error.hpp"

namespace mixsup::train::loss_math {

// log(1 + e^z) without overflow or loss of precision for large |z|.
inline double softplus(double z) noexcept {
  return std::max(z, 0.0) + std::log1p(std::exp(-std::fabs(z)));
}

inline double sigmoid(double x) noexcept {
  if (x >= 0.0) {
    return 1.0 / (1.0 + std::exp(-x));
  }
  const double e = std::exp(x);
  return e / (1.0 + e);
}

// std::pow is slow, and the focal loss runs over every pixel and class: the default exponents
// (2 and 4) take the multiplication path.
inline double power(double x, double e) noexcept {
  if (e == 2.0) {
    return x * x;
  }
  if (e == 4.0) {
    const double x2 = x * x;
    return x2 * x2;
  }
  return std::pow(x, e);
}

inline void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want) {
    throw AssignError(std::string(what) + " holds " + std::to_string(got) + " values, expected " +
                      std::to_string(want));
  }
}

// Cross-entropy of two logits (a direction bin pair) against bin `target`; adds its gradient
// times `scale` to grad[0..1] when grad is not null. Returns the unscaled loss.
inline double two_bin_cross_entropy(const float* logits, std::size_t target, double scale,
                                    float* grad) noexcept {
  const double a = logits[0];
  const double b = logits[1];
  const double m = std::max(a, b);
  const double log_z = m + std::log(std::exp(a - m) + std::exp(b - m));
  const double logit[2] = {a, b};
  if (grad != nullptr) {
    for (std::size_t c = 0; c < 2; ++c) {
      const double p = std::exp(logit[c] - log_z);
      grad[c] += static_cast<float>((p - (c == target ? 1.0 : 0.0)) * scale);
    }
  }
  return log_z - logit[target];
}

}  // namespace mixsup::train::loss_math
