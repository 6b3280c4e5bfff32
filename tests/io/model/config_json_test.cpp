#include "mixsup/model/config_json.hpp"

#include <gtest/gtest.h>

namespace mixsup::model {
namespace {

detectors::Config unusual() {
  detectors::Config c;
  c.grid = {.x_min = -12.8F,
            .x_max = 12.8F,
            .y_min = -6.4F,
            .y_max = 6.4F,
            .z_min = -2.5F,
            .z_max = 0.5F,
            .pillar = 0.2F};
  c.capacity = {.max_points = 1234, .max_pillars = 567};
  c.backbone.pfn_channels = 16;
  c.backbone.channels = {8, 16, 24};
  c.backbone.convs = {0, 1, 3};
  c.backbone.up_channels = 12;
  c.backbone.head_channels = 20;
  c.backbone.box_head_channels = 28;
  c.decode = {.score_threshold = 0.3F,
              .pre_max = 77,
              .post_max = 33,
              .nms = detectors::NmsKind::circle,
              .nms_iou = 0.25F,
              .circle_radius = {1.5F, 0.25F, 0.75F},
              .size_prior = {{{4.5F, 1.9F, 1.7F}, {0.5F, 0.4F, 1.9F}, {2.0F, 0.7F, 1.6F}}}};
  return c;
}

bool same(const detectors::Config& a, const detectors::Config& b) {
  return config_to_json(a) == config_to_json(b);
}

TEST(ConfigJson, RoundTripsEveryField) {
  const detectors::Config c = unusual();
  detectors::Config back;
  ASSERT_EQ(config_from_json(config_to_json(c), back), "");
  EXPECT_TRUE(same(c, back));
  EXPECT_EQ(back.backbone.convs[2], 3);
  EXPECT_EQ(back.backbone.box_head_channels, 28);
  EXPECT_EQ(back.decode.nms, detectors::NmsKind::circle);
  EXPECT_FLOAT_EQ(back.grid.pillar, 0.2F);
  EXPECT_FLOAT_EQ(back.decode.size_prior[1][2], 1.9F);
  EXPECT_FALSE(same(c, detectors::Config{}));
}

TEST(ConfigJson, AMissingSizePriorIsTheDefaultOrUnitForOldWeightsFiles) {
  detectors::Config back;
  ASSERT_EQ(config_from_json("{}", back), "");
  EXPECT_EQ(back.decode.size_prior, detectors::kKittiSizePrior);
  ASSERT_EQ(config_from_json("{}", back, MissingSizePrior::unit_prior), "");
  EXPECT_EQ(back.decode.size_prior, detectors::kUnitSizePrior);
  // A prior that is there wins either way.
  ASSERT_EQ(config_from_json(config_to_json(unusual()), back, MissingSizePrior::unit_prior), "");
  EXPECT_TRUE(same(back, unusual()));
}

TEST(ConfigJson, DirectionBinsRoundTripAndAreWrittenOnlyWhenOn) {
  detectors::Config c = unusual();
  EXPECT_EQ(config_to_json(c).find("direction_bins"), std::string::npos);  // old bytes kept
  c.backbone.direction_bins = 2;
  detectors::Config back;
  ASSERT_EQ(config_from_json(config_to_json(c), back), "");
  EXPECT_EQ(back.backbone.direction_bins, 2);
  ASSERT_EQ(config_from_json("{}", back), "");
  EXPECT_EQ(back.backbone.direction_bins, 0);
  EXPECT_NE(config_from_json(R"({"backbone": {"direction_bins": 3}})", back), "");
}

TEST(ConfigJson, PointFeaturesRoundTripAndAreWrittenOnlyWithoutXAndY) {
  detectors::Config c = unusual();
  EXPECT_EQ(config_to_json(c).find("point_features"), std::string::npos);  // old bytes kept
  c.point_features.absolute_xy = false;
  detectors::Config back;
  ASSERT_EQ(config_from_json(config_to_json(c), back), "");
  EXPECT_FALSE(back.point_features.absolute_xy);
  EXPECT_TRUE(same(back, c));
  ASSERT_EQ(config_from_json("{}", back), "");
  EXPECT_TRUE(back.point_features.absolute_xy);
  EXPECT_NE(config_from_json(R"({"point_features": {"absolute_xy": 0}})", back)
                .find("point_features.absolute_xy: expected true or false"),
            std::string::npos);
  EXPECT_NE(config_from_json(R"({"point_features": {"xy": false}})", back).find("unknown field"),
            std::string::npos);
}

TEST(ConfigJson, TheArchitectureRoundTripsAndIsWrittenOnlyForAnchorPillar) {
  detectors::Config c = unusual();
  EXPECT_EQ(config_to_json(c).find("architecture"), std::string::npos);  // old bytes kept
  c.architecture = detectors::Architecture::anchor_pillar;
  c.backbone.direction_bins = 2;
  EXPECT_NE(config_to_json(c).find("\"anchor-pillar\""), std::string::npos);
  detectors::Config back;
  ASSERT_EQ(config_from_json(config_to_json(c), back), "");
  EXPECT_EQ(back.architecture, detectors::Architecture::anchor_pillar);
  EXPECT_TRUE(same(c, back));
  ASSERT_EQ(config_from_json("{}", back), "");
  EXPECT_EQ(back.architecture, detectors::Architecture::centerpoint_pillar);
  ASSERT_EQ(config_from_json(R"({"architecture": "centerpoint-pillar"})", back), "");
  EXPECT_EQ(back.architecture, detectors::Architecture::centerpoint_pillar);
  EXPECT_NE(config_from_json(R"({"architecture": "pointrcnn"})", back).find("architecture"),
            std::string::npos);
  // anchor-pillar without its direction output is refused by validate().
  EXPECT_NE(config_from_json(R"({"architecture": "anchor-pillar"})", back), "");
}

TEST(ConfigJson, SensorMountHeightRoundTripsAndIsWrittenOnlyWhenNotKittis) {
  detectors::Config c = unusual();
  EXPECT_EQ(config_to_json(c).find("sensor"), std::string::npos);  // old bytes kept
  detectors::Config back;
  ASSERT_EQ(config_from_json("{}", back), "");
  EXPECT_EQ(back.sensor.mount_height, 1.73F);  // a config without it: KITTI's Velodyne
  c.sensor.mount_height = 1.9F;
  ASSERT_EQ(config_from_json(config_to_json(c), back), "");
  EXPECT_EQ(back.sensor.mount_height, 1.9F);
  EXPECT_NE(config_from_json(R"({"sensor": {"mount_height": -1}})", back), "");
  EXPECT_NE(config_from_json(R"({"sensor": {"height": 1.9}})", back), "");  // unknown field
}

TEST(ConfigJson, MissingFieldsTakeTheDefaults) {
  detectors::Config back = unusual();
  ASSERT_EQ(config_from_json(R"({"decode": {"post_max": 50}})", back), "");
  detectors::Config expected;
  expected.decode.post_max = 50;
  EXPECT_TRUE(same(back, expected));
}

TEST(ConfigJson, RefusesBadInputWithAMessageAndLeavesTheOutput) {
  const auto refuses = [](const char* text, std::string_view words) {
    detectors::Config out = unusual();
    const std::string problem = config_from_json(text, out);
    EXPECT_NE(problem.find(words), std::string::npos) << text << " -> " << problem;
    EXPECT_TRUE(same(out, unusual()));
  };
  refuses("{", "not JSON");
  refuses("[]", "expected an object");
  refuses(R"({"grid": {"pilar": 0.2}})", "unknown field \"pilar\"");
  refuses(R"({"extra": 1})", "unknown field \"extra\"");
  refuses(R"({"grid": {"pillar": "big"}})", "grid.pillar: expected a number");
  refuses(R"({"capacity": {"max_points": 1.5}})", "capacity.max_points: expected an integer");
  refuses(R"({"capacity": {"max_points": 1e12}})", "expected an integer");
  refuses(R"({"backbone": {"channels": [1, 2]}})", "backbone.channels: expected an array of 3");
  refuses(R"({"decode": {"nms": "square"}})", "decode.nms");
  refuses(R"({"grid": {"pillar": 0.3}})", "whole numbers");  // valid JSON, invalid config
  refuses(R"({"decode": {"size_prior": {"car": [4, 2, 1.5]}}})", "missing \"pedestrian\"");
  refuses(
      R"({"decode": {"size_prior": {"car": [4, 2], "pedestrian": [1, 1, 1], "cyclist": [1, 1, 1]}}})",
      "decode.size_prior.car: expected an array of 3");
  refuses(
      R"({"decode": {"size_prior": {"car": [4, 2, 0], "pedestrian": [1, 1, 1], "cyclist": [1, 1, 1]}}})",
      "size_prior entries");
}

}  // namespace
}  // namespace mixsup::model
