#pragma once
// Little-endian field access shared by the reader and the writer. Shifts rather than memcpy of
// host integers, so the encoding does not depend on the host's byte order.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mixsup::weights::detail {

inline void put_u32(std::vector<std::byte>& out, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) {
    out[at + i] = static_cast<std::byte>((v >> (8U * i)) & 0xFFU);
  }
}

inline void put_u64(std::vector<std::byte>& out, std::size_t at, std::uint64_t v) noexcept {
  for (std::size_t i = 0; i < 8; ++i) {
    out[at + i] = static_cast<std::byte>((v >> (8U * i)) & 0xFFU);
  }
}

[[nodiscard]] inline std::uint32_t get_u32(const std::byte* p) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    v |= static_cast<std::uint32_t>(p[i]) << (8U * i);
  }
  return v;
}

[[nodiscard]] inline std::uint64_t get_u64(const std::byte* p) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    v |= static_cast<std::uint64_t>(p[i]) << (8U * i);
  }
  return v;
}

}  // namespace mixsup::weights::detail
