#pragma once
// The data splits every experiment draws from, by seed (offline/sim/README.md, "Splits"):
// training frames, validation frames that every recipe choice is made on, and test frames that
// only the final tables are evaluated on. Frame i of a run with seed s is simulated from
// frame_seed(s, i), so the splits never share a frame while they hold fewer than kSeedStride
// frames each.

#include <cstdint>
#include <optional>
#include <string_view>

namespace mixsup::sim {

enum class Split : std::uint8_t { train, validation, test };

inline constexpr std::uint64_t kSeedStride = 1'000'003;

[[nodiscard]] constexpr std::uint64_t frame_seed(std::uint64_t run_seed,
                                                 std::uint64_t index) noexcept {
  return run_seed * kSeedStride + index;
}

[[nodiscard]] constexpr std::uint64_t split_seed(Split s) noexcept {
  switch (s) {
    case Split::train:
      return 1000;
    case Split::validation:
      return 2000;
    case Split::test:
      return 3000;
  }
  return 0;
}

// "train", "validation" (or "val") and "test"; nullopt for anything else.
[[nodiscard]] constexpr std::optional<Split> parse_split(std::string_view name) noexcept {
  if (name == "train") {
    return Split::train;
  }
  if (name == "validation" || name == "val") {
    return Split::validation;
  }
  if (name == "test") {
    return Split::test;
  }
  return std::nullopt;
}

}  // namespace mixsup::sim
