#include "mixsup/dds/detections.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/sample.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::dds {
namespace {

std::vector<detectors::Detection> some_detections(std::size_t n) {
  std::vector<detectors::Detection> dets(n);
  const float pi = std::numbers::pi_v<float>;
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = static_cast<float>(i);
    detectors::Detection& d = dets[i];
    d.box = {10.0F + f, -5.0F + 0.5F * f,      -1.0F + 0.1F * f, 4.0F + 0.01F * f, 1.8F,
             1.5F,      -pi + 0.3F * f + 0.01F};
    d.box.yaw = std::remainder(d.box.yaw, 2.0F * pi);
    d.cls = static_cast<std::int32_t>(i % 3);
    d.score = 0.3F + 0.05F * f;
  }
  dets.back().box.yaw = pi;  // the (-pi, pi] end point must come back as +pi
  return dets;
}

TEST(DdsDetections, LabelsMapBothWays) {
  EXPECT_EQ(autoware_label(static_cast<std::int32_t>(io::ObjectClass::car)), object_label::kCar);
  EXPECT_EQ(autoware_label(static_cast<std::int32_t>(io::ObjectClass::pedestrian)),
            object_label::kPedestrian);
  EXPECT_EQ(autoware_label(static_cast<std::int32_t>(io::ObjectClass::cyclist)),
            object_label::kBicycle);
  EXPECT_EQ(autoware_label(7), object_label::kUnknown);
  EXPECT_EQ(autoware_label(-1), object_label::kUnknown);
  EXPECT_EQ(mixsup_class(object_label::kTruck), -1);
  EXPECT_EQ(mixsup_class(object_label::kUnknown), -1);
  for (std::int32_t c = 0; c < io::kNumObjectClasses; ++c) {
    EXPECT_EQ(mixsup_class(autoware_label(c)), c);
  }
}

TEST(DdsDetections, HeadingSignIsAvailableOnlyFromAModelWithADirectionOutput) {
  const auto dets = some_detections(3);
  Sample<DetectedObjectsMsg> msg;
  reserve_detected_objects(msg.get(), 4);
  ASSERT_EQ(fill_detected_objects(dets, 1, "base_link", msg.get(), true), 3U);
  EXPECT_EQ(msg->objects._buffer[2].kinematics.orientation_availability,
            orientation_availability::kAvailable);
  ASSERT_EQ(fill_detected_objects(dets, 1, "base_link", msg.get(), false), 3U);
  EXPECT_EQ(msg->objects._buffer[2].kinematics.orientation_availability,
            orientation_availability::kSignUnknown);
}

TEST(DdsDetections, RoundTrip) {
  const auto dets = some_detections(12);
  Sample<DetectedObjectsMsg> msg;
  reserve_detected_objects(msg.get(), 16);
  const auto* objects = msg->objects._buffer;
  ASSERT_EQ(fill_detected_objects(dets, 42'000'000'001, "base_link", msg.get()), 12U);
  EXPECT_EQ(msg->objects._buffer, objects);
  EXPECT_EQ(msg->objects._length, 12U);
  EXPECT_STREQ(msg->header.frame_id, "base_link");
  EXPECT_EQ(msg->header.stamp.sec, 42);
  EXPECT_EQ(msg->header.stamp.nanosec, 1U);
  const DetectedObjectMsg& first = msg->objects._buffer[0];
  EXPECT_EQ(first.shape.type, shape_type::kBoundingBox);
  EXPECT_EQ(first.shape.footprint.points._length, 0U);
  EXPECT_EQ(first.kinematics.orientation_availability, orientation_availability::kSignUnknown);
  EXPECT_FALSE(first.kinematics.has_twist);
  EXPECT_FALSE(first.kinematics.has_position_covariance);
  EXPECT_EQ(first.kinematics.pose_with_covariance.pose.orientation.x, 0.0);
  EXPECT_EQ(first.classification._length, 1U);
  EXPECT_EQ(first.classification._buffer[0].probability, dets[0].score);

  std::vector<detectors::Detection> back(20);
  ASSERT_EQ(read_detected_objects(msg.get(), back), 12U);
  for (std::size_t i = 0; i < dets.size(); ++i) {
    EXPECT_NEAR(back[i].box.x, dets[i].box.x, 1e-6) << i;
    EXPECT_NEAR(back[i].box.y, dets[i].box.y, 1e-6) << i;
    EXPECT_NEAR(back[i].box.z, dets[i].box.z, 1e-6) << i;
    EXPECT_NEAR(back[i].box.l, dets[i].box.l, 1e-6) << i;
    EXPECT_NEAR(back[i].box.w, dets[i].box.w, 1e-6) << i;
    EXPECT_NEAR(back[i].box.h, dets[i].box.h, 1e-6) << i;
    EXPECT_NEAR(back[i].box.yaw, dets[i].box.yaw, 1e-6) << i;
    EXPECT_EQ(back[i].cls, dets[i].cls) << i;
    EXPECT_EQ(back[i].score, dets[i].score) << i;
  }
  EXPECT_GT(back[11].box.yaw, 0.0F);  // +pi stays +pi
}

TEST(DdsDetections, TruncatesToCapacity) {
  const auto dets = some_detections(10);
  Sample<DetectedObjectsMsg> msg;
  reserve_detected_objects(msg.get(), 4);
  EXPECT_EQ(fill_detected_objects(dets, 0, "base_link", msg.get()), 4U);
  std::vector<detectors::Detection> back(2);
  EXPECT_EQ(read_detected_objects(msg.get(), back), 2U);
  EXPECT_EQ(back[1].score, dets[1].score);
  // Refilling with fewer shrinks the list; nothing is reallocated.
  const auto* objects = msg->objects._buffer;
  EXPECT_EQ(fill_detected_objects(std::span(dets).first(1), 0, "b", msg.get()), 1U);
  EXPECT_EQ(msg->objects._length, 1U);
  EXPECT_EQ(msg->objects._buffer, objects);
}

TEST(DdsDetections, UnpreparedMessageGetsNothing) {
  const auto dets = some_detections(3);
  Sample<DetectedObjectsMsg> msg;
  EXPECT_EQ(fill_detected_objects(dets, 0, "base_link", msg.get()), 0U);
  std::vector<detectors::Detection> back(3);
  EXPECT_EQ(read_detected_objects(msg.get(), back), 0U);
}

TEST(DdsDetections, MostProbableClassificationWins) {
  Sample<DetectedObjectsMsg> msg;
  reserve_detected_objects(msg.get(), 1);
  const auto dets = some_detections(1);
  ASSERT_EQ(fill_detected_objects(dets, 0, "f", msg.get()), 1U);
  auto& cls = msg->objects._buffer[0].classification;
  reserve(cls, 3);
  cls._length = 3;
  cls._buffer[0] = {object_label::kTruck, 0.2F};
  cls._buffer[1] = {object_label::kPedestrian, 0.7F};
  cls._buffer[2] = {object_label::kCar, 0.1F};
  std::vector<detectors::Detection> back(1);
  ASSERT_EQ(read_detected_objects(msg.get(), back), 1U);
  EXPECT_EQ(back[0].cls, static_cast<std::int32_t>(io::ObjectClass::pedestrian));
}

}  // namespace
}  // namespace mixsup::dds
