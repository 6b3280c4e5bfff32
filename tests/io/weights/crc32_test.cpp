#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <gtest/gtest.h>

#include "mixsup/weights/format.hpp"

namespace mixsup::weights {
namespace {

std::span<const std::byte> as_bytes(std::string_view s) {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}

TEST(WeightsCrc32, MatchesTheStandardCheckValue) {
  // The published check value of CRC-32/ISO-HDLC (zlib, PNG).
  EXPECT_EQ(crc32(as_bytes("123456789")), 0xCBF43926U);
  EXPECT_EQ(crc32(as_bytes("")), 0U);
  EXPECT_EQ(crc32(as_bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339U);
}

TEST(WeightsCrc32, RunningChecksumEqualsOneShot) {
  const std::string_view text = "frozen weights, checked in two pieces";
  const std::uint32_t whole = crc32(as_bytes(text));
  const std::uint32_t first = crc32(as_bytes(text.substr(0, 11)));
  EXPECT_EQ(crc32(as_bytes(text.substr(11)), first), whole);
  EXPECT_NE(crc32(as_bytes("frozen weights, checked in two pieceS")), whole);
}

}  // namespace
}  // namespace mixsup::weights
