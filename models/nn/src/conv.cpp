#include "mixsup/nn/conv.hpp"

#include <algorithm>
#include <cstring>

#include <Eigen/Core>

#include "mixsup/nn/gemm.hpp"

#include "detail.hpp"

// How the convolutions run, and why (figures: bench/conv_bench, one thread, -march=native on
// this AVX-512 host):
//
// A convolution is one GEMM: out [out_c x pixels] = W [out_c x k*k*in_c] * patches [k*k*in_c x
// pixels]; NHWC maps are exactly these column-major matrices. Eigen's GEMM packs the patches
// into its own panel format anyway, so the only cost the convolution adds is building the
// patch columns. We build them for one block of output pixels at a time (row-blocked im2col)
// sized to stay in L2, then run Eigen's kernels on that block with packing buffers from the
// caller's scratch (gemm.cpp). Each tap row of a patch is one memcpy of kernel * in_c floats
// (the kx taps of one row are contiguous in NHWC). Measured, this runs at 0.93-1.3 x a plain
// Eigen GEMM of the same M x K x N: the plain product of a whole 256 x 256 map streams its
// 65,536-column operand through DRAM in panels, the blocked one works from L2. The block size
// hardly matters between 64 and 1,024 pixels (64 -> 64 at 128 x 128: 111-118 GFLOP/s) and
// falls beyond (104 at 2,048, 91 at 4,096).
// Not chosen: a full im2col (9 x the input as scratch: 150 MB for 64 channels at 256 x 256,
// through DRAM twice); nine shifted GEMMs of depth in_c (not built: they re-read and re-write
// the output nine times at depths of 32-128, where Eigen's kernel is furthest from peak).
// A 1x1 stride-1 convolution needs no patches at all: the input map is the GEMM operand.
// Bias and the activation are applied per block while the block is hot.
//
// Orientation: Eigen's AVX-512 micro-kernel covers 48 rows x 4 columns, so with 32 output
// channels one might expect running it along pixels (C^T = patches^T W^T, then a transpose of
// the block) to win. Measured, it does not: the row-major packing of the patches and the
// transpose cost more than the kernel gains (32 -> 32 at 256 x 256: 93 GFLOP/s along channels,
// 89 along pixels; 64 -> 64 at 128 x 128: 119 vs 105). Channels is the default; the other
// orientation stays selectable for CPUs where the balance differs.

namespace mixsup::nn {
namespace {

// Patches per block: at most 384 KiB, inside this CPU's 1 MiB L2 together with Eigen's packed
// panels; 160 pixels for 64 input channels, in the flat part of conv_bench's block sweep.
constexpr std::size_t kPatchBudgetFloats = 96 * 1024;
// A 1x1 convolution blocks its output only for the epilogue's sake.
constexpr std::ptrdiff_t kDirectBlockPixels = 2048;

struct ConvGeometry {
  Status status = Status::ok;
  std::ptrdiff_t ho = 0;
  std::ptrdiff_t wo = 0;
  std::ptrdiff_t depth = 0;  // k * k * in_c
  bool direct = false;       // 1x1, stride 1, no padding: no patches
  bool pixel_rows = false;   // GEMM over pixels x channels, then a transpose
  std::ptrdiff_t block = 0;  // output pixels per block
  GemmBlocking gemm{};
  std::size_t patch_floats = 0;
  std::size_t transpose_floats = 0;
  std::size_t scratch_floats = 0;
};

ConvGeometry conv_geometry(const Conv2dParams& p, Shape in, std::ptrdiff_t out_c) noexcept {
  ConvGeometry g;
  if (p.kernel < 1 || p.kernel > 7 || p.stride < 1 || p.stride > 4 || p.pad < 0 ||
      p.pad >= p.kernel || p.block_pixels < 0 || out_c <= 0 || !in.valid() || in.c <= 0) {
    g.status = Status::invalid_argument;
    return g;
  }
  const std::ptrdiff_t hp = in.h + 2 * p.pad;
  const std::ptrdiff_t wp = in.w + 2 * p.pad;
  if (hp < p.kernel || wp < p.kernel) {
    g.status = Status::shape_mismatch;
    return g;
  }
  g.ho = (hp - p.kernel) / p.stride + 1;
  g.wo = (wp - p.kernel) / p.stride + 1;
  g.depth = static_cast<std::ptrdiff_t>(p.kernel) * p.kernel * in.c;
  g.direct = p.kernel == 1 && p.stride == 1 && p.pad == 0;
  std::ptrdiff_t block = p.block_pixels;
  if (block == 0) {
    block = g.direct ? kDirectBlockPixels
                     : std::max<std::ptrdiff_t>(
                           16, static_cast<std::ptrdiff_t>(kPatchBudgetFloats) / g.depth / 16 * 16);
  }
  g.block = std::max<std::ptrdiff_t>(1, std::min(block, g.ho * g.wo));
  g.pixel_rows = p.orientation == GemmOrientation::pixels;
  g.gemm = g.pixel_rows ? gemm_blocking(g.block, out_c, g.depth)
                        : gemm_blocking(out_c, g.block, g.depth);
  g.patch_floats = g.direct ? 0 : aligned_floats(static_cast<std::size_t>(g.depth * g.block));
  g.transpose_floats = g.pixel_rows ? aligned_floats(static_cast<std::size_t>(out_c * g.block)) : 0;
  g.scratch_floats = g.patch_floats + g.transpose_floats + g.gemm.scratch_floats;
  return g;
}

// Patch columns for output pixels [p0, p0 + count) of one image; each column holds the taps
// in (ky, kx, c) order, matching the HWIO weights.
void im2col(const float* img, std::ptrdiff_t h, std::ptrdiff_t w, std::ptrdiff_t c,
            const Conv2dParams& p, std::ptrdiff_t wo, std::ptrdiff_t p0, std::ptrdiff_t count,
            float* patches) noexcept {
  const std::ptrdiff_t k = p.kernel;
  const std::ptrdiff_t row_floats = k * c;
  std::ptrdiff_t y = p0 / wo;
  std::ptrdiff_t x = p0 % wo;
  for (std::ptrdiff_t j = 0; j < count; ++j) {
    float* col = patches + j * k * row_floats;
    const std::ptrdiff_t iy0 = y * p.stride - p.pad;
    const std::ptrdiff_t ix0 = x * p.stride - p.pad;
    const std::ptrdiff_t kx_lo = std::clamp<std::ptrdiff_t>(-ix0, 0, k);
    const std::ptrdiff_t kx_hi = std::clamp<std::ptrdiff_t>(w - ix0, kx_lo, k);
    for (std::ptrdiff_t ky = 0; ky < k; ++ky) {
      float* dst = col + ky * row_floats;
      const std::ptrdiff_t iy = iy0 + ky;
      if (iy < 0 || iy >= h) {
        std::fill(dst, dst + row_floats, 0.0F);
        continue;
      }
      std::fill(dst, dst + kx_lo * c, 0.0F);
      std::memcpy(dst + kx_lo * c, img + (iy * w + ix0 + kx_lo) * c,
                  static_cast<std::size_t>((kx_hi - kx_lo) * c) * sizeof(float));
      std::fill(dst + kx_hi * c, dst + row_floats, 0.0F);
    }
    if (++x == wo) {
      x = 0;
      ++y;
    }
  }
}

}  // namespace

LayerPlan plan_conv2d(const Conv2dParams& params, Shape input,
                      std::ptrdiff_t out_channels) noexcept {
  const ConvGeometry g = conv_geometry(params, input, out_channels);
  if (g.status != Status::ok) {
    return {g.status, {}, 0};
  }
  return {Status::ok, {input.n, g.ho, g.wo, out_channels}, g.scratch_floats};
}

Status conv2d(const Conv2dParams& params, ConstTensor input, ConvWeights weights, Tensor output,
              std::span<float> scratch) noexcept {
  return conv2d_rows(params, input, weights, output, scratch, 0, output.h());
}

Status conv2d_rows(const Conv2dParams& params, ConstTensor input, ConvWeights weights,
                   Tensor output, std::span<float> scratch, std::ptrdiff_t row_begin,
                   std::ptrdiff_t row_end) noexcept {
  const std::ptrdiff_t out_c = output.c();
  const ConvGeometry g = conv_geometry(params, input.shape(), out_c);
  if (g.status != Status::ok) {
    return g.status;
  }
  const Shape in = input.shape();
  if (output.shape() != Shape{in.n, g.ho, g.wo, out_c} ||
      weights.weight.size() != static_cast<std::size_t>(g.depth * out_c) ||
      (!weights.bias.empty() && weights.bias.size() != static_cast<std::size_t>(out_c))) {
    return Status::shape_mismatch;
  }
  if (row_begin < 0 || row_end > g.ho || row_begin > row_end) {
    return Status::invalid_argument;
  }
  if (detail::overlaps(input.span(), output.span())) {
    return Status::invalid_argument;
  }
  if (scratch.size() < g.scratch_floats) {
    return Status::scratch_too_small;
  }
  if (!is_aligned(scratch.data())) {
    return Status::misaligned;
  }
  float* patches = scratch.data();
  float* transposed = scratch.data() + g.patch_floats;
  const std::span<float> gemm_scratch = scratch.subspan(g.patch_floats + g.transpose_floats);
  const std::ptrdiff_t out_pixels = g.ho * g.wo;
  for (std::ptrdiff_t img = 0; img < in.n; ++img) {
    const float* src = input.data() + img * in.h * in.w * in.c;
    float* dst = output.data() + img * out_pixels * out_c;
    for (std::ptrdiff_t p0 = row_begin * g.wo; p0 < row_end * g.wo; p0 += g.block) {
      const std::ptrdiff_t count = std::min(g.block, row_end * g.wo - p0);
      float* out_block = dst + p0 * out_c;
      const float* cols = src + p0 * in.c;
      std::ptrdiff_t ld = in.c;
      if (!g.direct) {
        im2col(src, in.h, in.w, in.c, params, g.wo, p0, count, patches);
        cols = patches;
        ld = g.depth;
      }
      Status s = Status::ok;
      if (g.pixel_rows) {
        // transposed [count x out_c] = patches^T [count x depth] * W^T [depth x out_c]; both
        // operands are the same memory read as row-major.
        detail::fill_bias_transposed(transposed, count, out_c, weights.bias);
        s = gemm_accumulate(count, out_c, g.depth, {cols, ld, Layout::row_major},
                            {weights.weight.data(), out_c, Layout::row_major}, transposed, count,
                            g.gemm, gemm_scratch);
        Eigen::Map<Eigen::MatrixXf>(out_block, out_c, count) =
            Eigen::Map<const Eigen::MatrixXf>(transposed, count, out_c).transpose();
      } else {
        detail::fill_bias(out_block, count, out_c, weights.bias);
        s = gemm_accumulate(out_c, count, g.depth, weights.weight.data(), out_c, cols, ld,
                            out_block, out_c, g.gemm, gemm_scratch);
      }
      if (s != Status::ok) {
        return s;
      }
      detail::apply_activation(params.activation, out_block, count * out_c);
    }
  }
  return Status::ok;
}

LayerPlan plan_conv_transpose2d(const ConvTranspose2dParams& params, Shape input,
                                std::ptrdiff_t out_channels) noexcept {
  if (params.stride < 1 || params.stride > 8 || out_channels <= 0 || !input.valid() ||
      input.c <= 0) {
    return {Status::invalid_argument, {}, 0};
  }
  const std::ptrdiff_t s = params.stride;
  const GemmBlocking gemm =
      gemm_blocking(s * out_channels, std::max<std::ptrdiff_t>(input.w, 1), input.c);
  return {Status::ok, {input.n, input.h * s, input.w * s, out_channels}, gemm.scratch_floats};
}

// With kernel == stride the output pixels of different input pixels never overlap. Output
// row y*s + i, read as a column-major [s*out_c x w] matrix, is exactly W_i [s*out_c x in_c] *
// input row y [in_c x w], where W_i is the slice ky = i of the [in_c][ky][kx][out_c] weights
// (leading dimension s*s*out_c). So each output row is one GEMM written in place: no scratch
// map and no scatter pass.
Status conv_transpose2d(const ConvTranspose2dParams& params, ConstTensor input, ConvWeights weights,
                        Tensor output, std::span<float> scratch) noexcept {
  const std::ptrdiff_t out_c = output.c();
  const LayerPlan plan = plan_conv_transpose2d(params, input.shape(), out_c);
  if (plan.status != Status::ok) {
    return plan.status;
  }
  const Shape in = input.shape();
  const std::ptrdiff_t s = params.stride;
  if (output.shape() != plan.output ||
      weights.weight.size() != static_cast<std::size_t>(in.c * s * s * out_c) ||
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
  const GemmBlocking gemm = gemm_blocking(s * out_c, std::max<std::ptrdiff_t>(in.w, 1), in.c);
  const std::ptrdiff_t wo = in.w * s;
  for (std::ptrdiff_t img = 0; img < in.n; ++img) {
    for (std::ptrdiff_t y = 0; y < in.h; ++y) {
      const float* row_in = input.data() + ((img * in.h + y) * in.w) * in.c;
      for (std::ptrdiff_t i = 0; i < s; ++i) {
        float* row_out = output.data() + ((img * in.h + y) * s + i) * wo * out_c;
        detail::fill_bias(row_out, wo, out_c, weights.bias);
        const Status st =
            gemm_accumulate(s * out_c, in.w, in.c, weights.weight.data() + i * s * out_c,
                            s * s * out_c, row_in, in.c, row_out, s * out_c, gemm, scratch);
        if (st != Status::ok) {
          return st;
        }
        detail::apply_activation(params.activation, row_out, wo * out_c);
      }
    }
  }
  return Status::ok;
}

}  // namespace mixsup::nn
