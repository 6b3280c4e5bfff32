// What can be checked without a participant (no Cyclone threads): names and QoS.

#include "mixsup/dds/entities.hpp"

#include <gtest/gtest.h>

namespace mixsup::dds {
namespace {

TEST(DdsTopicName, FollowsRos2) {
  EXPECT_EQ(Topic::dds_topic_name("/points"), "rt/points");
  EXPECT_EQ(Topic::dds_topic_name("points"), "rt/points");
  EXPECT_EQ(Topic::dds_topic_name("/perception/objects"), "rt/perception/objects");
}

TEST(DdsQos, ReliableKeepLastXcdr1) {
  dds_qos_t* qos = make_qos(QosSpec{true, 3});
  ASSERT_NE(qos, nullptr);
  dds_history_kind_t history{};
  std::int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(qos, &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 3);
  dds_reliability_kind_t reliability{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(qos, &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(blocking, DDS_MSECS(kMaxBlockingMs));
  dds_durability_kind_t durability{};
  ASSERT_TRUE(dds_qget_durability(qos, &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_VOLATILE);
  uint32_t n = 0;
  dds_data_representation_id_t* ids = nullptr;
  ASSERT_TRUE(dds_qget_data_representation(qos, &n, &ids));
  ASSERT_EQ(n, 1U);
  EXPECT_EQ(ids[0], DDS_DATA_REPRESENTATION_XCDR1);
  dds_free(ids);
  dds_delete_qos(qos);
}

TEST(DdsQos, BestEffortAndBadDepth) {
  dds_qos_t* qos = make_qos(QosSpec{false, 1});
  ASSERT_NE(qos, nullptr);
  dds_reliability_kind_t reliability{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(qos, &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_BEST_EFFORT);
  dds_delete_qos(qos);
  EXPECT_EQ(make_qos(QosSpec{true, 0}), nullptr);
}

TEST(DdsError, OkOnlyForZero) {
  EXPECT_TRUE(DdsError{}.ok());
  EXPECT_FALSE((DdsError{DDS_RETCODE_TIMEOUT, "t"}).ok());
}

}  // namespace
}  // namespace mixsup::dds
