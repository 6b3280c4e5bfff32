#pragma once
// Naive double-precision references for the nn layers, and seeded random inputs. Loops are
// written straight from the layers' definitions, independent of the kernels' blocking.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn::testing {

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  // Own mapping from 24 random bits: the same numbers on every platform.
  float uniform(double lo, double hi) {
    return static_cast<float>(lo + (hi - lo) * static_cast<double>(gen_() >> 8) / (1U << 24));
  }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(gen_() % n); }

 private:
  std::mt19937 gen_;
};

inline AlignedBuffer random_buffer(std::size_t n, Rng& rng, double lo = -1.0, double hi = 1.0) {
  AlignedBuffer b(n);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = rng.uniform(lo, hi);
  }
  return b;
}

inline Tensor view(AlignedBuffer& b, Shape s) {
  Tensor t;
  if (make_view(b.span(), s, t) != Status::ok) {
    std::abort();
  }
  return t;
}

inline ConstTensor cview(const AlignedBuffer& b, Shape s) {
  ConstTensor t;
  if (make_view(b.span(), s, t) != Status::ok) {
    std::abort();
  }
  return t;
}

// Largest |got - want| divided by max(1, largest |want|): the error relative to the output's
// magnitude.
inline double relative_error(std::span<const float> got, std::span<const double> want) {
  if (got.size() != want.size()) {
    return 1e30;
  }
  double err = 0.0;
  double mag = 1.0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!std::isfinite(got[i])) {
      return 1e30;
    }
    err = std::max(err, std::abs(static_cast<double>(got[i]) - want[i]));
    mag = std::max(mag, std::abs(want[i]));
  }
  return err / mag;
}

struct ConvCase {
  int kernel;
  int stride;
  int pad;
};

// out[n, yo, xo, co] = b[co] + sum in[n, yo*s - p + ky, xo*s - p + kx, ci] * w[ky][kx][ci][co]
inline std::vector<double> conv_reference(std::span<const float> in, Shape s, ConvCase cc,
                                          std::span<const float> w, std::span<const float> bias,
                                          std::ptrdiff_t out_c, bool relu) {
  const std::ptrdiff_t ho = (s.h + 2 * cc.pad - cc.kernel) / cc.stride + 1;
  const std::ptrdiff_t wo = (s.w + 2 * cc.pad - cc.kernel) / cc.stride + 1;
  std::vector<double> out(static_cast<std::size_t>(s.n * ho * wo * out_c));
  for (std::ptrdiff_t n = 0; n < s.n; ++n) {
    for (std::ptrdiff_t yo = 0; yo < ho; ++yo) {
      for (std::ptrdiff_t xo = 0; xo < wo; ++xo) {
        for (std::ptrdiff_t co = 0; co < out_c; ++co) {
          double acc = bias.empty() ? 0.0 : bias[static_cast<std::size_t>(co)];
          for (std::ptrdiff_t ky = 0; ky < cc.kernel; ++ky) {
            for (std::ptrdiff_t kx = 0; kx < cc.kernel; ++kx) {
              const std::ptrdiff_t iy = yo * cc.stride - cc.pad + ky;
              const std::ptrdiff_t ix = xo * cc.stride - cc.pad + kx;
              if (iy < 0 || iy >= s.h || ix < 0 || ix >= s.w) {
                continue;
              }
              for (std::ptrdiff_t ci = 0; ci < s.c; ++ci) {
                acc += static_cast<double>(
                           in[static_cast<std::size_t>(((n * s.h + iy) * s.w + ix) * s.c + ci)]) *
                       static_cast<double>(w[static_cast<std::size_t>(
                           ((ky * cc.kernel + kx) * s.c + ci) * out_c + co)]);
              }
            }
          }
          out[static_cast<std::size_t>(((n * ho + yo) * wo + xo) * out_c + co)] =
              relu ? std::max(acc, 0.0) : acc;
        }
      }
    }
  }
  return out;
}

// out[n, y*s + i, x*s + j, co] = b[co] + sum_ci in[n, y, x, ci] * w[ci][i][j][co]
inline std::vector<double> conv_transpose_reference(std::span<const float> in, Shape s, int stride,
                                                    std::span<const float> w,
                                                    std::span<const float> bias,
                                                    std::ptrdiff_t out_c, bool relu) {
  const std::ptrdiff_t k = stride;
  const std::ptrdiff_t ho = s.h * k;
  const std::ptrdiff_t wo = s.w * k;
  std::vector<double> out(static_cast<std::size_t>(s.n * ho * wo * out_c));
  for (std::ptrdiff_t n = 0; n < s.n; ++n) {
    for (std::ptrdiff_t yo = 0; yo < ho; ++yo) {
      for (std::ptrdiff_t xo = 0; xo < wo; ++xo) {
        const std::ptrdiff_t y = yo / k;
        const std::ptrdiff_t x = xo / k;
        const std::ptrdiff_t i = yo % k;
        const std::ptrdiff_t j = xo % k;
        for (std::ptrdiff_t co = 0; co < out_c; ++co) {
          double acc = bias.empty() ? 0.0 : bias[static_cast<std::size_t>(co)];
          for (std::ptrdiff_t ci = 0; ci < s.c; ++ci) {
            acc += static_cast<double>(
                       in[static_cast<std::size_t>(((n * s.h + y) * s.w + x) * s.c + ci)]) *
                   static_cast<double>(
                       w[static_cast<std::size_t>(((ci * k + i) * k + j) * out_c + co)]);
          }
          out[static_cast<std::size_t>(((n * ho + yo) * wo + xo) * out_c + co)] =
              relu ? std::max(acc, 0.0) : acc;
        }
      }
    }
  }
  return out;
}

}  // namespace mixsup::nn::testing
