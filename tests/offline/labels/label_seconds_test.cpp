// The optional per-label seconds of the label-set file (written by `mixsup annotate`): files
// without it read and write back exactly as before, files with it keep it bit for bit.

#include <string>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"
#include "mixsup/labels/label_set_file.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

// A version-1 file as `mixsup labels` wrote it before the field existed.
constexpr const char* kOldFile = R"({
  "format": "mixsup-label-set",
  "version": 1,
  "dataset": "d",
  "config": {"mode":"box_share","share":0.5,"boost":{},"noise":0,"click_margin":0.1,"click_sigma":0.05,"seed":7},
  "summary": {"frames":1,"objects":2,"boxes":1,"clusters":1,"dropped":0,"cost":0.57},
  "frames": [
    {"id":"000000","objects":2,"skipped_empty":0,"dropped":[],"boxes":[{"object":1,"class":"Car","box":[6.0,0.0,-1.0,1.0,0.8,1.5,0.3]}],"clusters":[{"object":0,"class":"Pedestrian","centre":[0.0,0.0,-1.0],"radius":0.5,"points":[0,1,2]}]}
  ]
}
)";

TEST(LabelSecondsTest, OldFilesReadWithoutSecondsAndWriteBackUnchanged) {
  const LabelSet set = label_set_from_json(kOldFile, "old.json");
  ASSERT_EQ(set.frames.size(), 1U);
  ASSERT_EQ(set.frames[0].boxes.size(), 1U);
  ASSERT_EQ(set.frames[0].clusters.size(), 1U);
  EXPECT_FALSE(set.frames[0].boxes[0].seconds.has_value());
  EXPECT_FALSE(set.frames[0].clusters[0].seconds.has_value());
  const std::string text = label_set_to_json(set);
  EXPECT_EQ(text.find("seconds"), std::string::npos);
  EXPECT_EQ(label_set_to_json(label_set_from_json(text, "again")), text);

  // A simulated set (mixsup labels) carries no seconds either.
  const auto frames = testing::make_dataset(4, 3, {2, 1, 1}, 5);
  LabelConfig cfg;
  cfg.share = 0.3;
  EXPECT_EQ(label_set_to_json(make_label_set(frames, cfg, "d")).find("seconds"), std::string::npos);
}

TEST(LabelSecondsTest, RecordedSecondsRoundTripExactly) {
  LabelSet set = label_set_from_json(kOldFile, "old.json");
  set.frames[0].boxes[0].seconds = 12.345678F;
  set.frames[0].clusters[0].seconds = 0.0F;  // recorded as zero, not absent
  const std::string text = label_set_to_json(set);
  EXPECT_NE(text.find("\"seconds\":12.345678"), std::string::npos) << text;
  const LabelSet back = label_set_from_json(text, "new.json");
  testing::expect_same(set, back);
  ASSERT_TRUE(back.frames[0].clusters[0].seconds.has_value());
  EXPECT_EQ(*back.frames[0].clusters[0].seconds, 0.0F);
  EXPECT_EQ(label_set_to_json(back), text);
}

TEST(LabelSecondsTest, BadSecondsNameTheKey) {
  LabelSet set = label_set_from_json(kOldFile, "old.json");
  set.frames[0].clusters[0].seconds = 3.5F;
  std::string text = label_set_to_json(set);
  const std::string written = "\"seconds\":3.5";
  const auto at = text.find(written);
  ASSERT_NE(at, std::string::npos);
  for (const std::string bad : {"\"seconds\":-3", "\"seconds\":\"3\""}) {
    std::string t = text;
    t.replace(at, written.size(), bad);
    try {
      (void)label_set_from_json(t, "bad.json");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const LabelError& e) {
      EXPECT_NE(std::string(e.what()).find("frames[0].clusters[0].seconds"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace mixsup::labels
