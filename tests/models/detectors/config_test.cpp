#include "mixsup/detectors/config.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "small_config.hpp"

namespace mixsup::detectors {
namespace {

TEST(Config, DefaultsAreValidAndGiveThe160x160Canvas) {
  const Config c;
  EXPECT_EQ(validate(c), "");
  EXPECT_EQ(c.grid.width(), 160);
  EXPECT_EQ(c.grid.height(), 160);
  EXPECT_EQ(c.head_width(), 80);
  EXPECT_FLOAT_EQ(c.head_cell(), 0.64F);
}

TEST(Config, RefusesEachBadField) {
  const auto refuses = [](auto edit, std::string_view words) {
    Config c = testing::small_config();
    edit(c);
    const std::string_view problem = validate(c);
    EXPECT_NE(problem.find(words), std::string_view::npos) << "got: " << problem;
  };
  refuses([](Config& c) { c.grid.pillar = 0.0F; }, "pillar must be > 0");
  refuses([](Config& c) { c.grid.x_max = c.grid.x_min; }, "max must exceed");
  refuses([](Config& c) { c.grid.z_min = std::numeric_limits<float>::quiet_NaN(); }, "finite");
  refuses([](Config& c) { c.grid.x_max = 12.9F; }, "whole numbers");
  refuses([](Config& c) { c.grid.x_max = 12.8F + 0.32F; }, "multiple of 8");
  refuses([](Config& c) { c.capacity.max_pillars = 0; }, "capacity");
  refuses([](Config& c) { c.backbone.channels[1] = 0; }, "backbone");
  refuses([](Config& c) { c.backbone.box_head_channels = -1; }, "backbone");
  refuses([](Config& c) { c.decode.score_threshold = 1.0F; }, "score_threshold");
  refuses([](Config& c) { c.decode.post_max = c.decode.pre_max + 1; }, "post_max");
  refuses([](Config& c) { c.decode.circle_radius[2] = -1.0F; }, "radii");
  refuses(
      [](Config& c) {
        c.refine.enabled = true;
        c.refine.proposals = c.decode.post_max;
        c.point_features.absolute_xy = false;
      },
      "needs point_features.absolute_xy");
}

}  // namespace
}  // namespace mixsup::detectors
