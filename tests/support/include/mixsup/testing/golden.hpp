#pragma once
// Exact-bits golden values. Float results depend on the host as well as on the code: Eigen's
// GEMM blocking follows the cache sizes it queries, and compiler flags (-march=native, the
// sanitizer builds, emulated targets) change the kernels' rounding. So a golden value is
// recorded together with this host fingerprint: the cache sizes plus the bits of a
// convolution and a linear layer called directly. A test compares its golden values only where
// the fingerprint matches, and otherwise skips with the fingerprint to record anew.

#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::testing {

inline constexpr std::uint64_t kFnvBasis = 0xCBF29CE484222325ULL;

// FNV-1a over raw bytes: exact, not within a tolerance.
inline std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = kFnvBasis) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h = (h ^ p[i]) * 0x100000001B3ULL;
  }
  return h;
}

inline std::uint64_t fnv1a(std::span<const float> v, std::uint64_t h = kFnvBasis) {
  return fnv1a(v.data(), v.size_bytes(), h);
}

inline std::uint64_t host_fingerprint() {
  std::uint64_t h = kFnvBasis;
  for (const std::ptrdiff_t c :
       {Eigen::l1CacheSize(), Eigen::l2CacheSize(), Eigen::l3CacheSize()}) {
    h = fnv1a(&c, sizeof(c), h);
  }
  // Sizes that take the blocked GEMM path (more than one block of output pixels).
  const nn::Shape in_s{1, 40, 40, 64};
  nn::AlignedBuffer in(in_s.size());
  nn::AlignedBuffer weight(static_cast<std::size_t>(3 * 3 * 64 * 64));
  std::uint32_t state = 12345;
  const auto next = [&state]() {
    state = state * 1664525U + 1013904223U;
    return static_cast<float>(state >> 8U) / 16777216.0F - 0.5F;
  };
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i] = next();
  }
  for (std::size_t i = 0; i < weight.size(); ++i) {
    weight[i] = next();
  }
  nn::ConstTensor x;
  nn::Tensor y;
  nn::Conv2dParams p;
  const nn::LayerPlan plan = nn::plan_conv2d(p, in_s, 64);
  nn::AlignedBuffer out(plan.output.size());
  nn::AlignedBuffer scratch(plan.scratch_floats + 1);
  if (nn::make_view(std::span<const float>(in.span()), in_s, x) != nn::Status::ok ||
      nn::make_view(out.span(), plan.output, y) != nn::Status::ok ||
      nn::conv2d(p, x, {weight.span(), {}}, y, scratch.span()) != nn::Status::ok) {
    return 0;
  }
  h = fnv1a(out.span(), h);
  nn::ConstTensor rows;
  nn::Tensor lin;
  const nn::Shape rows_s = nn::Shape::matrix(1600, 64);
  nn::AlignedBuffer lin_out(static_cast<std::size_t>(1600 * 64));
  if (nn::make_view(std::span<const float>(in.span()), rows_s, rows) != nn::Status::ok ||
      nn::make_view(lin_out.span(), nn::Shape::matrix(1600, 64), lin) != nn::Status::ok ||
      nn::linear(rows, {std::span<const float>(weight.span()).first(64 * 64), {}}, lin,
                 scratch.span()) != nn::Status::ok) {
    return 0;
  }
  return fnv1a(lin_out.span(), h);
}

}  // namespace mixsup::testing
