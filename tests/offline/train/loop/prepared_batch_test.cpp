#include "mixsup/train/loop/prepared_batch.hpp"

#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/geometry/box.hpp"

namespace mixsup::train {
namespace {

// The trainer's targets and the detector's decoding are written in two rooms; a target decoded
// at its own pixel must give back the labelled box, for every class and its size prior.
TEST(AssignConfigFor, TargetsDecodeBackToTheLabelledBoxForEveryClass) {
  const detectors::Config model;  // the shipped defaults, with their size prior
  const AssignConfig cfg = assign_config_for(model, {3, 2, 2});
  validate(cfg);
  EXPECT_EQ(cfg.geometry.cell, model.head_cell());
  EXPECT_EQ(cfg.geometry.cols, model.head_width());
  const std::array<geometry::Box, 3> boxes = {{{20.3F, -3.1F, -0.8F, 4.4F, 1.7F, 1.5F, 0.7F},
                                               {12.1F, 6.2F, -0.9F, 0.7F, 0.5F, 1.8F, -2.0F},
                                               {30.7F, 1.9F, -1.0F, 1.9F, 0.6F, 1.7F, 3.0F}}};
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    Sample s;
    s.boxes.push_back({static_cast<io::ObjectClass>(k), boxes[k]});  // no points: box centre
    const Targets t = assign(s, cfg);
    ASSERT_EQ(t.entries.size(), 1U);
    const RegressionEntry& e = t.entries[0];
    const auto row =
        static_cast<std::int32_t>(e.pixel / static_cast<std::uint32_t>(cfg.geometry.cols));
    const auto col =
        static_cast<std::int32_t>(e.pixel % static_cast<std::uint32_t>(cfg.geometry.cols));
    const std::span<const float, detectors::kRegressionChannels> reg(e.target.data(),
                                                                     e.target.size());
    const geometry::Box back =
        detectors::decode_box(model, static_cast<std::int32_t>(k), row, col, reg);
    const geometry::Box& b = boxes[k];
    EXPECT_NEAR(back.x, b.x, 1e-4) << k;
    EXPECT_NEAR(back.y, b.y, 1e-4) << k;
    EXPECT_NEAR(back.z, b.z, 1e-6) << k;
    EXPECT_NEAR(back.l, b.l, 1e-5) << k;
    EXPECT_NEAR(back.w, b.w, 1e-5) << k;
    EXPECT_NEAR(back.h, b.h, 1e-5) << k;
    EXPECT_NEAR(back.yaw, b.yaw, 1e-5) << k;
    // The prior is in play: these targets are not the plain log sizes.
    EXPECT_GT(std::abs(e.target[kLogL] - std::log(b.l)), 0.05F) << k;
  }
}

}  // namespace
}  // namespace mixsup::train
