#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/weights/format.hpp"

namespace mixsup::weights {
namespace {

// Byte-at-a-time table: the checksum runs once per load over a few MB, far below the cost of
// reading the file, so slicing-by-8 would buy nothing worth its code.
constexpr std::array<std::uint32_t, 256> make_table() noexcept {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) {
      c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1U) : c >> 1U;
    }
    table[i] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();

}  // namespace

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) noexcept {
  std::uint32_t c = ~crc;
  for (const std::byte b : bytes) {
    c = kTable[(c ^ static_cast<std::uint32_t>(b)) & 0xFFU] ^ (c >> 8U);
  }
  return ~c;
}

}  // namespace mixsup::weights
