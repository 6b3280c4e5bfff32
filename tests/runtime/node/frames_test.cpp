#include "mixsup/node/frames.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

namespace mixsup::node {
namespace {

// Applies a PointTransform in double (the reader applies it in float).
void apply(const dds::PointTransform& tf, const double p[3], double out[3]) {
  for (int i = 0; i < 3; ++i) {
    out[i] = tf.r[3 * i] * p[0] + tf.r[3 * i + 1] * p[1] + tf.r[3 * i + 2] * p[2] + tf.t[i];
  }
}

TEST(NodeFrames, ParsesAMountAndRefusesMalformedOnes) {
  SensorMount m;
  ASSERT_EQ(parse_mount("velodyne_top 1.2 -0.1 1.9 0 0.02 3.14159", m), "");
  EXPECT_EQ(m.frame_id, "velodyne_top");
  EXPECT_DOUBLE_EQ(m.x, 1.2);
  EXPECT_DOUBLE_EQ(m.y, -0.1);
  EXPECT_DOUBLE_EQ(m.z, 1.9);
  EXPECT_DOUBLE_EQ(m.pitch, 0.02);
  EXPECT_DOUBLE_EQ(m.yaw, 3.14159);
  for (const char* bad : {"", "velodyne", "velodyne 0 0 1.73 0 0", "velodyne 0 0 1.73 0 0 x",
                          "velodyne 0 0 1.73 0 0 0 7", "velodyne 0 0 nan 0 0 0"}) {
    SensorMount out;
    EXPECT_NE(parse_mount(bad, out), "") << bad;
  }
}

// The sensor frame's pose in the vehicle frame, then vehicle -> model by z - mount height.
TEST(NodeFrames, SensorToModelComposesTheMountAndTheModelHeight) {
  // KITTI's Velodyne at 1.73 m with a model trained there: nothing moves, points copied.
  EXPECT_TRUE(sensor_to_model({"velodyne", 0, 0, 1.73, 0, 0, 0}, 1.73F).identity);
  // The vehicle frame: z - 1.73.
  const dds::PointTransform vehicle = sensor_to_model({}, 1.73);
  EXPECT_FALSE(vehicle.identity);
  const double ground[3] = {10.0, 2.0, 0.0};
  double m[3];
  apply(vehicle, ground, m);
  EXPECT_NEAR(m[2], -1.73, 1e-6);
  // A roof sensor 2.0 m up, 1.5 m ahead of the vehicle origin, pitched down 0.05 rad and
  // turned backwards: a point 10 m in front of the sensor along its own x axis.
  const SensorMount roof{"lidar", 1.5, 0.0, 2.0, 0.0, 0.05, std::numbers::pi};
  const dds::PointTransform tf = sensor_to_model(roof, 1.73);
  const double p[3] = {10.0, 0.0, 0.0};
  apply(tf, p, m);
  // R = Rz(pi) Ry(0.05): x' = -10 cos 0.05, z' = -10 sin 0.05; then + (1.5, 0, 2.0 - 1.73).
  EXPECT_NEAR(m[0], 1.5 - 10.0 * std::cos(0.05), 1e-5);
  EXPECT_NEAR(m[1], 0.0, 1e-5);
  EXPECT_NEAR(m[2], 2.0 - 1.73 - 10.0 * std::sin(0.05), 1e-5);
}

TEST(NodeFrames, TableFindsByNameAndRefusesDuplicatesAndOverflow) {
  FrameTable t;
  ASSERT_EQ(t.add("base_link", sensor_to_model({}, 1.73)), "");
  ASSERT_EQ(t.add("velodyne", sensor_to_model({"velodyne", 0, 0, 1.73, 0, 0, 0}, 1.73)), "");
  EXPECT_NE(t.add("velodyne", dds::PointTransform{}), "");  // twice
  EXPECT_NE(t.add("", dds::PointTransform{}), "");
  EXPECT_NE(t.add(std::string(FrameTable::kMaxName + 1, 'x'), dds::PointTransform{}), "");
  ASSERT_NE(t.find("velodyne"), nullptr);
  EXPECT_TRUE(t.find("velodyne")->identity);
  ASSERT_NE(t.find("base_link"), nullptr);
  EXPECT_FALSE(t.find("base_link")->identity);
  EXPECT_EQ(t.find("velodyne_top"), nullptr);
  EXPECT_EQ(t.find("velo"), nullptr);  // a prefix is not a match
  EXPECT_EQ(t.find(""), nullptr);
  EXPECT_EQ(t.find(nullptr), nullptr);
  for (std::size_t i = t.size(); i < FrameTable::kMaxFrames; ++i) {
    ASSERT_EQ(t.add("f" + std::to_string(i), dds::PointTransform{}), "");
  }
  EXPECT_NE(t.add("one_more", dds::PointTransform{}), "");
}

}  // namespace
}  // namespace mixsup::node
