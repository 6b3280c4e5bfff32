#pragma once
// Tensors are views over caller-owned float buffers: the trainer owns its buffers, the runtime
// carves them from one arena. A view never owns or allocates. Layout is NHWC (channels fastest)
// for BEV maps; a matrix of rows x features (points, pillars) is the shape {rows, 1, 1, c}.
// Every layer that works per row (linear, batch norm, activations) treats n*h*w as the row
// count, so a BEV map and a point matrix go through the same kernels.

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "mixsup/nn/status.hpp"

namespace mixsup::nn {

// Buffers start on 64-byte boundaries: one AVX-512 register, one cache line. Sub-buffers laid
// out with aligned_floats() keep that for every buffer in an arena.
inline constexpr std::size_t kAlignment = 64;
inline constexpr std::size_t kAlignFloats = kAlignment / sizeof(float);

[[nodiscard]] constexpr std::size_t aligned_floats(std::size_t floats) noexcept {
  return (floats + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
}

[[nodiscard]] inline bool is_aligned(const void* p) noexcept {
  return reinterpret_cast<std::uintptr_t>(p) % kAlignment == 0;
}

struct Shape {
  std::ptrdiff_t n = 0;
  std::ptrdiff_t h = 0;
  std::ptrdiff_t w = 0;
  std::ptrdiff_t c = 0;

  [[nodiscard]] static constexpr Shape matrix(std::ptrdiff_t rows, std::ptrdiff_t cols) noexcept {
    return {rows, 1, 1, cols};
  }
  [[nodiscard]] constexpr std::ptrdiff_t rows() const noexcept { return n * h * w; }
  [[nodiscard]] constexpr std::ptrdiff_t pixels() const noexcept { return h * w; }
  [[nodiscard]] constexpr std::size_t size() const noexcept {
    return static_cast<std::size_t>(n * h * w * c);
  }
  [[nodiscard]] constexpr bool valid() const noexcept {
    return n >= 0 && h >= 0 && w >= 0 && c >= 0;
  }
  friend constexpr bool operator==(const Shape&, const Shape&) = default;
};

template <typename T>
class TensorView {
 public:
  constexpr TensorView() noexcept = default;
  // A read-only view of a writable one.
  template <typename U>
  requires(std::is_same_v<T, const U>) constexpr TensorView(
      const TensorView<U>& other) noexcept  // NOLINT(google-explicit-constructor)
      : data_(other.data()), shape_(other.shape()) {}

  [[nodiscard]] constexpr T* data() const noexcept { return data_; }
  [[nodiscard]] constexpr const Shape& shape() const noexcept { return shape_; }
  [[nodiscard]] constexpr std::size_t size() const noexcept { return shape_.size(); }
  [[nodiscard]] constexpr std::span<T> span() const noexcept { return {data_, size()}; }
  [[nodiscard]] constexpr std::ptrdiff_t n() const noexcept { return shape_.n; }
  [[nodiscard]] constexpr std::ptrdiff_t h() const noexcept { return shape_.h; }
  [[nodiscard]] constexpr std::ptrdiff_t w() const noexcept { return shape_.w; }
  [[nodiscard]] constexpr std::ptrdiff_t c() const noexcept { return shape_.c; }
  [[nodiscard]] constexpr std::ptrdiff_t rows() const noexcept { return shape_.rows(); }

  template <typename U>
  friend Status make_view(std::span<U> buffer, Shape shape, TensorView<U>& out) noexcept;

 private:
  constexpr TensorView(T* data, Shape shape) noexcept : data_(data), shape_(shape) {}
  T* data_ = nullptr;
  Shape shape_{};
};

using Tensor = TensorView<float>;
using ConstTensor = TensorView<const float>;

// The only way to make a view: checks the shape, the 64-byte alignment and that the buffer
// holds the shape (it may hold more: arenas hand out rounded-up slots). On failure `out` is
// left as it was.
template <typename T>
[[nodiscard]] Status make_view(std::span<T> buffer, Shape shape, TensorView<T>& out) noexcept {
  if (!shape.valid()) {
    return Status::invalid_argument;
  }
  if (buffer.size() < shape.size()) {
    return Status::buffer_too_small;
  }
  if (shape.size() > 0 && !is_aligned(buffer.data())) {
    return Status::misaligned;
  }
  out = TensorView<T>(buffer.data(), shape);
  return Status::ok;
}

}  // namespace mixsup::nn
