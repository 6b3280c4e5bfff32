#include "mixsup/dds/diagnostics.hpp"

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"

namespace mixsup::dds {
namespace {

TEST(DdsDiagnostics, FillThenReadGivesTheStatusesBack) {
  const std::vector<Diagnostic> in = {
      {diagnostic_level::kWarn,
       "mixsup-node: detector",
       "6 clouds refused in the last period",
       "centerpoint_pillar_mixsup.mixsupw",
       {{"frames_in", "18"}, {"refused", "6"}, {"input_hz", "9.9"}}},
      {diagnostic_level::kOk, "second", "", "", {}},
  };
  Sample<DiagnosticArrayMsg> msg;
  fill_diagnostic_array(in, 1'700'000'000'123'456'789, "base_link", msg.get());
  EXPECT_EQ(to_ns(msg->header.stamp), 1'700'000'000'123'456'789);
  EXPECT_STREQ(msg->header.frame_id, "base_link");
  ASSERT_EQ(msg->status._length, 2U);
  EXPECT_EQ(msg->status._buffer[0].level, diagnostic_level::kWarn);
  const std::vector<Diagnostic> out = read_diagnostic_array(msg.get());
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].name, in[0].name);
  EXPECT_EQ(out[0].message, in[0].message);
  EXPECT_EQ(out[0].hardware_id, in[0].hardware_id);
  ASSERT_EQ(out[0].values.size(), 3U);
  EXPECT_EQ(value_of(out[0], "refused"), "6");
  EXPECT_EQ(value_of(out[0], "input_hz"), "9.9");
  EXPECT_EQ(value_of(out[0], "missing"), "");
  EXPECT_EQ(out[1].level, diagnostic_level::kOk);
  EXPECT_TRUE(out[1].values.empty());
  // Filling again replaces (and frees: ASan checks) what the sample held.
  fill_diagnostic_array(std::vector<Diagnostic>{}, 0, nullptr, msg.get());
  EXPECT_EQ(msg->status._length, 0U);
  EXPECT_TRUE(read_diagnostic_array(msg.get()).empty());
}

TEST(DdsDiagnostics, LevelNamesAreRos2s) {
  EXPECT_EQ(level_name(diagnostic_level::kOk), "OK");
  EXPECT_EQ(level_name(diagnostic_level::kWarn), "WARN");
  EXPECT_EQ(level_name(diagnostic_level::kError), "ERROR");
  EXPECT_EQ(level_name(diagnostic_level::kStale), "STALE");
  EXPECT_EQ(level_name(7), "level 7");
}

}  // namespace
}  // namespace mixsup::dds
