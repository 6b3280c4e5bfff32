#pragma once
// On-disk constants of the frozen-weights file. README.md draws the layout; the reader and the
// writer share these numbers and nothing else, so a change here is a format change (bump
// kFormatVersion).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace mixsup::weights {

inline constexpr std::array<char, 8> kMagic = {'M', 'I', 'X', 'S', 'U', 'P', 'W', '\0'};
inline constexpr std::uint32_t kFormatVersion = 1;

// The payload, and every tensor in it, starts on this boundary: with a page-aligned mmap (or
// the reader's aligned buffer) each tensor pointer is then 64-byte aligned in memory, as the
// forward kernels require.
inline constexpr std::size_t kPayloadAlignment = 64;
inline constexpr std::size_t kPreambleBytes = 64;
inline constexpr std::size_t kTrailerBytes = 4;  // CRC-32 of everything before it
inline constexpr std::size_t kTableEntryFixedBytes = 32;
inline constexpr std::uint32_t kMaxRank = 8;

// Byte offsets of the preamble's fields (all little-endian).
namespace preamble {
inline constexpr std::size_t magic = 0;           // 8 bytes
inline constexpr std::size_t version = 8;         // u32
inline constexpr std::size_t tensor_count = 12;   // u32
inline constexpr std::size_t header_bytes = 16;   // u64: payload offset, multiple of 64
inline constexpr std::size_t payload_bytes = 24;  // u64
inline constexpr std::size_t arch_bytes = 32;     // u32
inline constexpr std::size_t reserved0 = 36;      // u32, zero
inline constexpr std::size_t config_bytes = 40;   // u64
inline constexpr std::size_t table_bytes = 48;    // u64
inline constexpr std::size_t reserved1 = 56;      // u64, zero
}  // namespace preamble

enum class DType : std::uint32_t { float32 = 1 };

[[nodiscard]] constexpr std::size_t dtype_bytes(DType dtype) noexcept {
  return dtype == DType::float32 ? 4 : 0;
}

[[nodiscard]] constexpr std::uint64_t round_up(std::uint64_t value, std::uint64_t to) noexcept {
  return (value + to - 1) / to * to;
}

// CRC-32 (IEEE 802.3, reflected, the polynomial of zlib and PNG) so a file can be checked with
// any standard tool; `crc` continues a running checksum over several calls.
[[nodiscard]] std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0) noexcept;

}  // namespace mixsup::weights
