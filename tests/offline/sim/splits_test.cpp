#include "mixsup/sim/splits.hpp"

#include <array>
#include <cstring>

#include <gtest/gtest.h>

#include "mixsup/sim/scene.hpp"

namespace mixsup::sim {
namespace {

constexpr std::array<Split, 3> kSplits{Split::train, Split::validation, Split::test};

// Up to a million frames per split, no frame seed is shared: the splits' seed ranges are
// [split_seed * stride, split_seed * stride + frames) and must not overlap.
TEST(SplitsTest, SplitSeedsAreDisjointForAMillionFramesEach) {
  constexpr std::uint64_t kFrames = 1'000'000;
  for (const Split a : kSplits) {
    for (const Split b : kSplits) {
      if (a == b) {
        continue;
      }
      const std::uint64_t lo_a = frame_seed(split_seed(a), 0);
      const std::uint64_t lo_b = frame_seed(split_seed(b), 0);
      EXPECT_TRUE(lo_a + kFrames <= lo_b || lo_b + kFrames <= lo_a)
          << static_cast<int>(a) << " and " << static_cast<int>(b);
    }
  }
}

TEST(SplitsTest, FirstFramesOfTheSplitsAreDifferentScenes) {
  std::array<Scene, 3> scenes;
  for (std::size_t k = 0; k < kSplits.size(); ++k) {
    scenes[k] = make_scene(preset("street"), frame_seed(split_seed(kSplits[k]), 0));
  }
  for (std::size_t a = 0; a < scenes.size(); ++a) {
    for (std::size_t b = a + 1; b < scenes.size(); ++b) {
      const bool same_size = scenes[a].primitives.size() == scenes[b].primitives.size();
      EXPECT_FALSE(same_size && std::memcmp(&scenes[a].objects[0].box, &scenes[b].objects[0].box,
                                            sizeof(geometry::Box)) == 0);
    }
  }
}

TEST(SplitsTest, NamesParse) {
  EXPECT_EQ(parse_split("train"), Split::train);
  EXPECT_EQ(parse_split("validation"), Split::validation);
  EXPECT_EQ(parse_split("val"), Split::validation);
  EXPECT_EQ(parse_split("test"), Split::test);
  EXPECT_FALSE(parse_split("Test").has_value());
  EXPECT_FALSE(parse_split("").has_value());
}

}  // namespace
}  // namespace mixsup::sim
