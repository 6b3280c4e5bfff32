#include "mixsup/nn/gemm.hpp"

#include <Eigen/Core>

#include "mixsup/nn/tensor.hpp"

// The driver below uses Eigen's internal GEMM entry (general_matrix_matrix_product::run) with
// a blocking object that points into caller scratch. Its signature is that of Eigen 3.4.
static_assert(EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4,
              "models/nn/src/gemm.cpp calls Eigen 3.4's internal GEMM driver");

namespace mixsup::nn {
namespace {

using Index = Eigen::Index;

class CallerBlocking : public Eigen::internal::level3_blocking<float, float> {
 public:
  CallerBlocking(float* block_a, float* block_b, const GemmBlocking& b) noexcept {
    m_blockA = block_a;
    m_blockB = block_b;
    m_mc = b.mc;
    m_nc = b.nc;
    m_kc = b.kc;
  }
};

template <int LhsOrder, int RhsOrder>
using Gemm = Eigen::internal::general_matrix_matrix_product<Index, float, LhsOrder, false, float,
                                                            RhsOrder, false, Eigen::ColMajor, 1>;

}  // namespace

GemmBlocking gemm_blocking(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k) noexcept {
  Index kc = k;
  Index mc = m;
  Index nc = n;
  Eigen::internal::computeProductBlockingSizes<float, float, 1, Index>(kc, mc, nc, Index{1});
  GemmBlocking b{kc, mc, nc, 0};
  b.scratch_floats = aligned_floats(static_cast<std::size_t>(kc * mc)) +
                     aligned_floats(static_cast<std::size_t>(kc * nc));
  return b;
}

Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
                       std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float* c,
                       std::ptrdiff_t ldc, std::span<float> scratch) noexcept {
  return gemm_accumulate(m, n, k, a, lda, b, ldb, c, ldc, gemm_blocking(m, n, k), scratch);
}

Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, const float* a,
                       std::ptrdiff_t lda, const float* b, std::ptrdiff_t ldb, float* c,
                       std::ptrdiff_t ldc, const GemmBlocking& blocking,
                       std::span<float> scratch) noexcept {
  return gemm_accumulate(m, n, k, {a, lda, Layout::col_major}, {b, ldb, Layout::col_major}, c, ldc,
                         blocking, scratch);
}

Status gemm_accumulate(std::ptrdiff_t m, std::ptrdiff_t n, std::ptrdiff_t k, GemmOperand a,
                       GemmOperand b, float* c, std::ptrdiff_t ldc, const GemmBlocking& blocking,
                       std::span<float> scratch) noexcept {
  const bool a_rows = a.layout == Layout::row_major;
  const bool b_rows = b.layout == Layout::row_major;
  if (m < 0 || n < 0 || k < 0 || a.ld < (a_rows ? k : m) || b.ld < (b_rows ? n : k) || ldc < m ||
      blocking.kc <= 0 || blocking.mc <= 0 || blocking.nc <= 0) {
    return Status::invalid_argument;
  }
  if (m == 0 || n == 0 || k == 0) {
    return Status::ok;
  }
  if (scratch.size() < blocking.scratch_floats) {
    return Status::scratch_too_small;
  }
  if (!is_aligned(scratch.data())) {
    return Status::misaligned;
  }
  float* block_a = scratch.data();
  float* block_b = block_a + aligned_floats(static_cast<std::size_t>(blocking.kc * blocking.mc));
  CallerBlocking caller(block_a, block_b, blocking);
  // info == nullptr: the sequential path even in a build with OpenMP.
  if (a_rows && b_rows) {
    Gemm<Eigen::RowMajor, Eigen::RowMajor>::run(m, n, k, a.data, a.ld, b.data, b.ld, c, 1, ldc,
                                                1.0F, caller, nullptr);
  } else if (a_rows) {
    Gemm<Eigen::RowMajor, Eigen::ColMajor>::run(m, n, k, a.data, a.ld, b.data, b.ld, c, 1, ldc,
                                                1.0F, caller, nullptr);
  } else if (b_rows) {
    Gemm<Eigen::ColMajor, Eigen::RowMajor>::run(m, n, k, a.data, a.ld, b.data, b.ld, c, 1, ldc,
                                                1.0F, caller, nullptr);
  } else {
    Gemm<Eigen::ColMajor, Eigen::ColMajor>::run(m, n, k, a.data, a.ld, b.data, b.ld, c, 1, ldc,
                                                1.0F, caller, nullptr);
  }
  return Status::ok;
}

}  // namespace mixsup::nn
