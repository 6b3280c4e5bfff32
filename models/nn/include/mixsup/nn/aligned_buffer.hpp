#pragma once
// An owning, 64-byte aligned, zero-filled float buffer for tests and offline code. The runtime
// does not use it: it carves every buffer from its arena. The allocation is exactly the size
// asked for, so AddressSanitizer catches a kernel that reads or writes past it.

#include <cstddef>
#include <new>
#include <span>
#include <utility>

#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

class AlignedBuffer {
 public:
  AlignedBuffer() noexcept = default;
  explicit AlignedBuffer(std::size_t floats)
      : size_(floats),
        data_(floats == 0 ? nullptr
                          : static_cast<float*>(::operator new (floats * sizeof(float),
                                                                std::align_val_t{kAlignment}))) {
    for (std::size_t i = 0; i < size_; ++i) {
      data_[i] = 0.0F;
    }
  }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  AlignedBuffer(AlignedBuffer&& other) noexcept
      : size_(std::exchange(other.size_, 0)), data_(std::exchange(other.data_, nullptr)) {}
  AlignedBuffer& operator=(AlignedBuffer&& other) noexcept {
    if (this != &other) {
      release();
      size_ = std::exchange(other.size_, 0);
      data_ = std::exchange(other.data_, nullptr);
    }
    return *this;
  }
  ~AlignedBuffer() { release(); }

  [[nodiscard]] float* data() noexcept { return data_; }
  [[nodiscard]] const float* data() const noexcept { return data_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::span<float> span() noexcept { return {data_, size_}; }
  [[nodiscard]] std::span<const float> span() const noexcept { return {data_, size_}; }
  float& operator[](std::size_t i) noexcept { return data_[i]; }
  const float& operator[](std::size_t i) const noexcept { return data_[i]; }

 private:
  void release() noexcept {
    if (data_ != nullptr) {
      ::operator delete (data_, std::align_val_t{kAlignment});
      data_ = nullptr;
    }
  }
  std::size_t size_ = 0;
  float* data_ = nullptr;
};

}  // namespace mixsup::nn
