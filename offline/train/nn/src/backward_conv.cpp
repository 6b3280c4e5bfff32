#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mixsup/train/backward.hpp"

#include "check.hpp"

// Backward of a convolution is two more GEMMs on the forward's im2col view:
//   forward     Y [out_c x P] = W [out_c x k*k*in_c] * patches [k*k*in_c x P]
//   weights     dW += dY * patches^T
//   input       dpatches = W^T * dY, then col2im adds each patch column back into dX.
// Patches are built for a band of output rows at a time so the scratch stays bounded (a full
// im2col of a 64-channel 256 x 256 map would be 150 MB). The band lives in per-thread scratch
// that only grows: a fresh 16 MB buffer per call is mapped and faulted in page by page, which
// took a quarter of a training step (mixsup train: 18.4 -> 24.1 samples/s without it).

namespace mixsup::train {
namespace {

using ConstMat = Eigen::Map<const Eigen::MatrixXf>;
using Mat = Eigen::Map<Eigen::MatrixXf>;

// Patch floats per band: 16 MB, plenty for the GEMMs to run near peak.
constexpr std::ptrdiff_t kBandFloats = std::ptrdiff_t{4} << 20;

void require_ok(std::string_view layer, nn::Status status) {
  if (status != nn::Status::ok) {
    throw TrainError(std::string(layer) + ": " + std::string(nn::describe(status)));
  }
}

// Per-thread buffers that only grow; `slot` tells apart the buffers one call needs at once.
float* thread_scratch(int slot, std::ptrdiff_t floats) {
  thread_local std::vector<float> buffers[2];
  std::vector<float>& b = buffers[slot];
  if (b.size() < static_cast<std::size_t>(floats)) {
    b.resize(static_cast<std::size_t>(floats));
  }
  return b.data();
}

}  // namespace

void conv2d_backward(const nn::Conv2dParams& params, nn::ConstTensor input,
                     std::span<const float> weight, nn::ConstTensor grad_out, nn::Tensor grad_in,
                     std::span<float> grad_weight, std::span<float> grad_bias) {
  constexpr std::string_view kLayer = "conv2d_backward";
  if (params.activation != nn::Activation::none) {
    throw TrainError(
        "conv2d_backward: fused activations are not differentiated; run the "
        "forward with Activation::none and a separate ReLU");
  }
  const nn::Shape in = input.shape();
  const std::ptrdiff_t out_c = grad_out.c();
  const nn::LayerPlan plan = nn::plan_conv2d(params, in, out_c);
  require_ok(kLayer, plan.status);
  detail::require_shape(kLayer, "grad_out", grad_out.shape(), plan.output);
  const std::ptrdiff_t k = params.kernel;
  const std::ptrdiff_t s = params.stride;
  const std::ptrdiff_t pad = params.pad;
  const std::ptrdiff_t depth = k * k * in.c;
  detail::require_size(kLayer, "weight", weight.size(), static_cast<std::size_t>(depth * out_c));
  const bool want_in = !detail::is_empty_view(grad_in);
  if (want_in) {
    detail::require_shape(kLayer, "grad_in", grad_in.shape(), in);
    std::fill(grad_in.data(), grad_in.data() + grad_in.size(), 0.0F);
  }
  const bool want_w = detail::wanted(kLayer, "grad_weight", grad_weight.size(), weight.size());
  const bool want_b =
      detail::wanted(kLayer, "grad_bias", grad_bias.size(), static_cast<std::size_t>(out_c));
  const std::ptrdiff_t ho = plan.output.h;
  const std::ptrdiff_t wo = plan.output.w;
  const ConstMat w(weight.data(), out_c, depth);
  const std::ptrdiff_t band =
      std::clamp<std::ptrdiff_t>(kBandFloats / std::max<std::ptrdiff_t>(depth * wo, 1), 1, ho);
  Mat patches(thread_scratch(0, depth * band * wo), depth, band * wo);
  for (std::ptrdiff_t img = 0; img < in.n; ++img) {
    const float* x_img = input.data() + img * in.h * in.w * in.c;
    for (std::ptrdiff_t y0 = 0; y0 < ho; y0 += band) {
      const std::ptrdiff_t y1 = std::min(ho, y0 + band);
      const std::ptrdiff_t cols = (y1 - y0) * wo;
      const ConstMat g(grad_out.data() + (img * ho + y0) * wo * out_c, out_c, cols);
      if (want_b) {
        Eigen::Map<Eigen::VectorXf>(grad_bias.data(), out_c) += g.rowwise().sum();
      }
      if (want_w) {
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
          for (std::ptrdiff_t x = 0; x < wo; ++x) {
            float* col = patches.data() + ((y - y0) * wo + x) * depth;
            for (std::ptrdiff_t ky = 0; ky < k; ++ky) {
              const std::ptrdiff_t iy = y * s - pad + ky;
              for (std::ptrdiff_t kx = 0; kx < k; ++kx) {
                const std::ptrdiff_t ix = x * s - pad + kx;
                float* dst = col + (ky * k + kx) * in.c;
                if (iy < 0 || iy >= in.h || ix < 0 || ix >= in.w) {
                  std::fill(dst, dst + in.c, 0.0F);
                } else {
                  const float* src = x_img + (iy * in.w + ix) * in.c;
                  std::copy(src, src + in.c, dst);
                }
              }
            }
          }
        }
        Mat(grad_weight.data(), out_c, depth).noalias() += g * patches.leftCols(cols).transpose();
      }
      if (want_in) {
        Mat dpatches(thread_scratch(1, depth * cols), depth, cols);
        dpatches.noalias() = w.transpose() * g;
        float* dx_img = grad_in.data() + img * in.h * in.w * in.c;
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
          for (std::ptrdiff_t x = 0; x < wo; ++x) {
            const float* col = dpatches.data() + ((y - y0) * wo + x) * depth;
            for (std::ptrdiff_t ky = 0; ky < k; ++ky) {
              const std::ptrdiff_t iy = y * s - pad + ky;
              if (iy < 0 || iy >= in.h) {
                continue;
              }
              for (std::ptrdiff_t kx = 0; kx < k; ++kx) {
                const std::ptrdiff_t ix = x * s - pad + kx;
                if (ix < 0 || ix >= in.w) {
                  continue;
                }
                const float* src = col + (ky * k + kx) * in.c;
                float* dst = dx_img + (iy * in.w + ix) * in.c;
                for (std::ptrdiff_t ch = 0; ch < in.c; ++ch) {
                  dst[ch] += src[ch];
                }
              }
            }
          }
        }
      }
    }
  }
}

// Transposed convolution with kernel == stride: input pixel (y, x) alone produces the s x s
// output block at (y s, x s), out_block [s*s*out_c] = Wt [s*s*out_c x in_c] * x [in_c], where
// the [in_c][k][k][out_c] weights are exactly Wt column-major. Gathering each block of dY into
// one column makes backward two plain GEMMs: dX = Wt^T dYb, dWt += dYb X^T.
void conv_transpose2d_backward(const nn::ConvTranspose2dParams& params, nn::ConstTensor input,
                               std::span<const float> weight, nn::ConstTensor grad_out,
                               nn::Tensor grad_in, std::span<float> grad_weight,
                               std::span<float> grad_bias) {
  constexpr std::string_view kLayer = "conv_transpose2d_backward";
  if (params.activation != nn::Activation::none) {
    throw TrainError(
        "conv_transpose2d_backward: fused activations are not differentiated; run "
        "the forward with Activation::none and a separate ReLU");
  }
  const nn::Shape in = input.shape();
  const std::ptrdiff_t out_c = grad_out.c();
  const nn::LayerPlan plan = nn::plan_conv_transpose2d(params, in, out_c);
  require_ok(kLayer, plan.status);
  detail::require_shape(kLayer, "grad_out", grad_out.shape(), plan.output);
  const std::ptrdiff_t s = params.stride;
  const std::ptrdiff_t block = s * s * out_c;
  detail::require_size(kLayer, "weight", weight.size(), static_cast<std::size_t>(in.c * block));
  const bool want_in = !detail::is_empty_view(grad_in);
  if (want_in) {
    detail::require_shape(kLayer, "grad_in", grad_in.shape(), in);
  }
  const bool want_w = detail::wanted(kLayer, "grad_weight", grad_weight.size(), weight.size());
  const bool want_b =
      detail::wanted(kLayer, "grad_bias", grad_bias.size(), static_cast<std::size_t>(out_c));
  if (want_b) {
    const ConstMat g_all(grad_out.data(), out_c, grad_out.rows());
    Eigen::Map<Eigen::VectorXf>(grad_bias.data(), out_c) += g_all.rowwise().sum();
  }
  if (!want_in && !want_w) {
    return;
  }
  const ConstMat wt(weight.data(), block, in.c);
  const std::ptrdiff_t pixels = in.h * in.w;
  const std::ptrdiff_t wo = in.w * s;
  Mat gathered(thread_scratch(0, block * pixels), block, pixels);
  for (std::ptrdiff_t img = 0; img < in.n; ++img) {
    const float* g_img = grad_out.data() + img * pixels * block;
    for (std::ptrdiff_t y = 0; y < in.h; ++y) {
      for (std::ptrdiff_t x = 0; x < in.w; ++x) {
        float* col = gathered.data() + (y * in.w + x) * block;
        for (std::ptrdiff_t ky = 0; ky < s; ++ky) {
          // The kx taps of one output row are contiguous in NHWC: one copy of s * out_c.
          const float* src = g_img + ((y * s + ky) * wo + x * s) * out_c;
          std::copy(src, src + s * out_c, col + ky * s * out_c);
        }
      }
    }
    const ConstMat x_img(input.data() + img * pixels * in.c, in.c, pixels);
    if (want_w) {
      Mat(grad_weight.data(), block, in.c).noalias() += gathered * x_img.transpose();
    }
    if (want_in) {
      Mat(grad_in.data() + img * pixels * in.c, in.c, pixels).noalias() = wt.transpose() * gathered;
    }
  }
}

}  // namespace mixsup::train
