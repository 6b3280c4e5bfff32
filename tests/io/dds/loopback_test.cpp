// Writer and reader on one participant: the samples go through Cyclone's serialiser and
// deserialiser, so this checks the IDL, the QoS match and the in-place take.

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/detections.hpp"
#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/testing/threads.hpp"

#include "dds_loop.hpp"

namespace mixsup::dds {
namespace {

std::vector<geometry::Point> cloud_points(std::size_t n, float shift) {
  std::vector<geometry::Point> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = static_cast<float>(i);
    points[i] = {0.001F * f + shift, -0.002F * f, 0.5F, static_cast<float>(i % 256) / 256.0F};
  }
  return points;
}

TEST(DdsLoopback, PointCloudArrivesIntoThePreSizedSample) {
  MIXSUP_REQUIRE_THREADS();
  constexpr std::size_t kPoints = 100'000;
  testing::Loop loop;
  const std::string failure =
      loop.open(Sample<PointCloud2Msg>::descriptor(), "points", QosSpec{true, 1});
  ASSERT_EQ(failure, "");

  Sample<PointCloud2Msg> out;
  ASSERT_TRUE(reserve_point_cloud(out.get(), kPoints));
  Sample<PointCloud2Msg> in;
  ASSERT_TRUE(reserve_point_cloud(in.get(), kPoints));
  const std::uint8_t* data = in->data._buffer;
  const char* frame_id = in->header.frame_id;
  const char* name0 = in->fields._buffer[0].name;

  std::vector<geometry::Point> got(kPoints);
  for (int round = 0; round < 2; ++round) {
    const auto points = cloud_points(kPoints, static_cast<float>(round));
    ASSERT_EQ(fill_cloud(points, 1'000'000'000LL * (round + 1), "lidar_top", out.get()), kPoints);
    const DdsError e = loop.writer.write(out.ptr());
    ASSERT_TRUE(e.ok()) << e.message;
    ASSERT_TRUE(loop.take_valid(in.ptr())) << "round " << round;

    // Cyclone deserialised into our buffers: the sequence's _maximum sufficed.
    EXPECT_EQ(in->data._buffer, data) << "round " << round;
    EXPECT_EQ(in->header.frame_id, frame_id) << "round " << round;
    EXPECT_EQ(in->fields._buffer[0].name, name0) << "round " << round;
    EXPECT_EQ(in->header.stamp.sec, round + 1);
    EXPECT_STREQ(in->header.frame_id, "lidar_top");

    CloudLayout layout;
    ASSERT_EQ(parse_layout(in.get(), kPoints, layout), CloudFault::none);
    std::size_t non_finite = 0;
    ASSERT_EQ(read_points(in.get(), layout, got, non_finite), kPoints);
    ASSERT_EQ(std::memcmp(got.data(), points.data(), kPoints * sizeof(geometry::Point)), 0);
  }
}

TEST(DdsLoopback, LargerCloudThanReservedGrowsTheBuffer) {
  MIXSUP_REQUIRE_THREADS();
  // _release is true, so Cyclone reallocates rather than truncating: the data stays whole.
  testing::Loop loop;
  ASSERT_EQ(loop.open(Sample<PointCloud2Msg>::descriptor(), "points_grow", QosSpec{true, 1}), "");
  Sample<PointCloud2Msg> out;
  ASSERT_TRUE(reserve_point_cloud(out.get(), 5000));
  Sample<PointCloud2Msg> in;
  ASSERT_TRUE(reserve_point_cloud(in.get(), 100));
  const auto points = cloud_points(5000, 0.0F);
  ASSERT_EQ(fill_cloud(points, 0, "lidar", out.get()), 5000U);
  ASSERT_TRUE(loop.writer.write(out.ptr()).ok());
  ASSERT_TRUE(loop.take_valid(in.ptr()));
  EXPECT_EQ(in->data._length, 5000U * 16U);
  EXPECT_GE(in->data._maximum, 5000U * 16U);
}

TEST(DdsLoopback, DetectedObjectsRoundTrip) {
  MIXSUP_REQUIRE_THREADS();
  testing::Loop loop;
  ASSERT_EQ(loop.open(Sample<DetectedObjectsMsg>::descriptor(), "objects", QosSpec{true, 1}), "");
  std::vector<detectors::Detection> dets(25);
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const auto f = static_cast<float>(i);
    dets[i].box = {f, -f, 0.5F, 4.0F, 1.9F, 1.6F, 0.1F * f - 1.2F};
    dets[i].cls = static_cast<std::int32_t>(i % 3);
    dets[i].score = 0.9F - 0.01F * f;
  }
  Sample<DetectedObjectsMsg> out;
  reserve_detected_objects(out.get(), 64);
  Sample<DetectedObjectsMsg> in;
  reserve_detected_objects(in.get(), 64);
  const auto* objects = in->objects._buffer;
  ASSERT_EQ(fill_detected_objects(dets, 5'000'000'000, "base_link", out.get()), 25U);
  ASSERT_TRUE(loop.writer.write(out.ptr()).ok());
  ASSERT_TRUE(loop.take_valid(in.ptr()));
  EXPECT_EQ(in->objects._buffer, objects);
  EXPECT_STREQ(in->header.frame_id, "base_link");
  EXPECT_EQ(in->header.stamp.sec, 5);
  std::vector<detectors::Detection> back(64);
  ASSERT_EQ(read_detected_objects(in.get(), back), 25U);
  for (std::size_t i = 0; i < dets.size(); ++i) {
    EXPECT_NEAR(back[i].box.x, dets[i].box.x, 1e-6);
    EXPECT_NEAR(back[i].box.y, dets[i].box.y, 1e-6);
    EXPECT_NEAR(back[i].box.yaw, dets[i].box.yaw, 1e-6);
    EXPECT_NEAR(back[i].box.l, dets[i].box.l, 1e-6);
    EXPECT_EQ(back[i].cls, dets[i].cls);
    EXPECT_EQ(back[i].score, dets[i].score);
  }
}

TEST(DdsLoopback, TimesOutWithoutData) {
  MIXSUP_REQUIRE_THREADS();
  testing::Loop loop;
  ASSERT_EQ(loop.open(Sample<PointCloud2Msg>::descriptor(), "quiet", QosSpec{false, 1}), "");
  EXPECT_FALSE(loop.reader.wait(20'000'000));
  Sample<PointCloud2Msg> in;
  dds_sample_info_t info{};
  EXPECT_EQ(loop.reader.take_one(in.ptr(), info), 0);
}

TEST(DdsLoopback, BadParticipantDomainIsAnErrorValue) {
  MIXSUP_REQUIRE_THREADS();
  Participant participant;
  const DdsError e = Participant::create(999'999, participant);
  EXPECT_FALSE(e.ok());
  EXPECT_FALSE(e.message.empty());
  EXPECT_FALSE(participant.valid());
}

}  // namespace
}  // namespace mixsup::dds
