#pragma once
// Matrix product on caller memory through Eigen's own GEMM kernels (packing + gebp micro-kernel),
// with the packing buffers taken from caller scratch. Eigen's ordinary `C.noalias() += A * B`
// heap-allocates its packing blocks whenever they exceed EIGEN_STACK_ALLOCATION_LIMIT (128 KiB),
// that is for every convolution-sized product; this entry point never does.
//
// All matrices are column-major with leading dimensions (NHWC maps are column-major matrices of
// channels x pixels): C (m x n, ldc) += A (m x k, lda) * B (k x n, ldb).

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/nn/status.hpp"

namespace mixsup::nn {

enum class Layout : std::uint8_t { col_major, row_major };

// One operand: its data, leading dimension and storage order.
struct GemmOperand {
  const float* data = nullptr;
  std::ptrdiff_t ld = 0;
  Layout layout = Layout::col_major;
};

struct GemmBlocking {
  std::ptrdiff_t kc = 0;  // depth of one packed panel
  std::ptrdiff_t mc = 0;  // rows of A packed at once
  std::ptrdiff_t nc = 0;  // columns of B packed at once
  std::size_t scratch_floats = 0;
};

// Eigen's cache-size heuristic for one thread, as used by its own products.
[[nodiscard]] GemmBlocking gemm_blocking(std::ptrdiff_t m, std::ptrdiff_t n,
                                         std::ptrdiff_t k) noexcept;

// scratch: 64-byte aligned, at least gemm_blocking(m, n, k).scratch_floats.
[[nodiscard]] Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
                                     const float* a, std::ptrdiff_t lda, const float* b,
                                     std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc,
                                     std::span<float> scratch) noexcept;

// The same with a blocking planned for a product at least this large (m, n, k each no
// larger than planned): lets a layer plan once and run many smaller blocks on that scratch.
[[nodiscard]] Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
                                     const float* a, std::ptrdiff_t lda, const float* b,
                                     std::ptrdiff_t ldb, float* c, std::ptrdiff_t ldc,
                                     const GemmBlocking& blocking,
                                     std::span<float> scratch) noexcept;

// General form: A (m x k) and B (k x n) in either storage order; C stays column-major.
[[nodiscard]] Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k,
                                     GemmOperand a, GemmOperand b, float* c, std::ptrdiff_t ldc,
                                     const GemmBlocking& blocking,
                                     std::span<float> scratch) noexcept;

}  // namespace mixsup::nn
