#include "mixsup/labels/label_set_file.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

std::vector<io::Frame> data() {
  auto frames = testing::make_dataset(12, 5, {3, 2, 1}, 31);
  // An odd frame id and a yaw that is not a short decimal, to test escaping and exact floats.
  frames[0].id = "weird \"id\"\\";
  frames[0].objects[0].box.yaw = 0.1234567F;
  return frames;
}

LabelConfig config() {
  LabelConfig cfg;
  cfg.share = 0.2;
  cfg.boost[2] = 0.5;
  cfg.noise = ClusterNoise::shift_enlarge_rotate;
  cfg.seed = 18446744073709551557ULL;  // above 2^63: must survive as an unsigned integer
  return cfg;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / ("mixsup_labels_" + name);
}

TEST(LabelSetFileTest, RoundTripsExactly) {
  const auto frames = data();
  const LabelSet set = make_label_set(frames, config(), "/data/sim/default-200");
  ASSERT_GT(set.num_boxes(), 0U);
  ASSERT_GT(set.num_clusters(), 0U);
  const auto path = temp_file("round_trip.json");
  write_label_set(path, set);
  const LabelSet back = read_label_set(path);
  testing::expect_same(set, back);
  EXPECT_EQ(back.config.seed, 18446744073709551557ULL);
  EXPECT_EQ(back.config.boost[2], 0.5);
  EXPECT_FALSE(back.config.boost[0].has_value());
  // Writing what was read gives the same bytes.
  EXPECT_EQ(label_set_to_json(back), label_set_to_json(set));
  std::filesystem::remove(path);
}

TEST(LabelSetFileTest, TheRecordedConfigReproducesTheSet) {
  const auto frames = data();
  const LabelSet set = make_label_set(frames, config(), "d");
  const LabelSet back = label_set_from_json(label_set_to_json(set), "mem");
  testing::expect_same(set, make_label_set(frames, back.config, back.dataset));
}

TEST(LabelSetFileTest, ABoxThatNamesNoObjectIsNullAndFitsItsFrame) {
  auto frames = data();
  LabelSet set = make_label_set(frames, config(), "d");
  ASSERT_FALSE(set.frames[0].boxes.empty());
  // A person's box where there is no ground truth (mixsup annotate on unlabelled frames).
  BoxLabel drawn = set.frames[0].boxes[0];
  drawn.object = kNoObject;
  drawn.box.x += 20.0F;
  set.frames[0].boxes.push_back(drawn);
  const std::string text = label_set_to_json(set);
  EXPECT_NE(text.find("\"object\":null"), std::string::npos);
  const LabelSet back = label_set_from_json(text, "mem");
  EXPECT_EQ(back.frames[0].boxes.back().object, kNoObject);
  EXPECT_EQ(label_set_to_json(back), text);
  EXPECT_NO_THROW(check_fits(frames, back));
  // Any other index must still name an object of the frame.
  set.frames[0].boxes.back().object = static_cast<std::uint32_t>(frames[0].objects.size());
  EXPECT_THROW(check_fits(frames, set), LabelError);
}

TEST(LabelSetFileTest, FloatsRoundTripForManyValues) {
  LabelSet set;
  set.frames.resize(1);
  Rng rng(4);
  for (std::uint32_t i = 0; i < 2000; ++i) {
    const auto f = [&](double lo, double hi) { return static_cast<float>(uniform(rng, lo, hi)); };
    set.frames[0].boxes.push_back({i,
                                   io::ObjectClass::car,
                                   {f(-80, 80), f(-80, 80), f(-3, 3), f(0.1, 20), f(0.1, 5),
                                    f(0.1, 5), f(-3.14159, 3.14159)}});
  }
  set.frames[0].num_objects = 2000;
  testing::expect_same(set, label_set_from_json(label_set_to_json(set), "mem"));
}

// Returns the message of the LabelError that reading text raises.
std::string error_of(const std::string& text) {
  try {
    (void)label_set_from_json(text, "bad.json");
  } catch (const LabelError& e) {
    return e.what();
  }
  return "no error";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) {
    text.replace(at, from.size(), to);
  }
  return text;
}

TEST(LabelSetFileTest, MalformedFilesNameTheKey) {
  const auto frames = data();
  const std::string good = label_set_to_json(make_label_set(frames, config(), "d"));
  ASSERT_EQ(error_of(good), "no error");
  const auto expect_error = [&](const std::string& text, const std::string& want) {
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find("bad.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(want), std::string::npos) << "want '" << want << "' in: " << msg;
  };
  expect_error(replaced(good, "\"seed\":", "\"sed\":"), "missing key 'config.seed'");
  expect_error(replaced(good, "\"share\":0.2", "\"share\":\"0.2\""),
               "key 'config.share' must be a number, got string");
  expect_error(replaced(good, "\"mode\":\"box_share\"", "\"mode\":\"boxes\""),
               "key 'config.mode' must be box_share");
  expect_error(replaced(good, "\"noise\":2", "\"noise\":5"),
               "key 'config.noise' must be at most 3");
  expect_error(replaced(good, "\"noise\":2", "\"noise\":-1"),
               "key 'config.noise' must be an unsigned integer");
  expect_error(replaced(good, "\"Cyclist\":0.5", "\"Truck\":0.5"), "config.boost");
  expect_error(replaced(good, "\"Cyclist\":0.5", "\"Cyclist\":1.5"), "boost of Cyclist");
  expect_error(replaced(good, "\"format\": \"mixsup-label-set\"", "\"format\": \"x\""),
               "key 'format'");
  expect_error(replaced(good, "\"version\": 1", "\"version\": 2"), "key 'version' is 2");
  expect_error(replaced(good, "\"clusters\":[{\"object\":", "\"clusters\":[{\"obj\":"),
               "missing key 'frames[0].clusters[0].object'");
  expect_error(replaced(good, "\"points\":[", "\"points\":[1.5,"),
               "key 'frames[0].clusters[0].points[0]' must be an unsigned integer, got number");
  expect_error(replaced(good, "\"points\":[", "\"points\":[100000000,"),
               "frames[0].clusters[0].points[1]' must be greater");
  expect_error(replaced(good, "\"boxes\":[{\"object\":", "\"boxes\":7,\"x\":[{\"object\":"),
               "key 'frames");  // frames[k].boxes must be an array
  expect_error(replaced(good, "\"class\":\"Car\"", "\"class\":\"Van\""),
               "must be Car, Pedestrian or Cyclist, got 'Van'");
  expect_error(replaced(good, "\"box\":[", "\"box\":[1,"), "must hold 7 numbers, holds 8");
  expect_error(replaced(good, "\"id\":", "\"id\":3,\"x\":"), "must be a string, got number");
  expect_error(replaced(good, "\"summary\": {\"frames\":12", "\"summary\": {\"frames\":13"),
               "summary.frames' says 13 but the frames hold 12");
  // A file cut short is not valid JSON.
  expect_error(good.substr(0, good.size() / 2), "not valid JSON");
  expect_error("[1, 2]", "must hold a JSON object");
}

TEST(LabelSetFileTest, FileErrorsNameThePath) {
  const auto missing = temp_file("does_not_exist.json");
  try {
    (void)read_label_set(missing);
    FAIL();
  } catch (const LabelError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
  }
  EXPECT_THROW(write_label_set(temp_file("no_such_dir") / "x.json", LabelSet{}), LabelError);
}

}  // namespace
}  // namespace mixsup::labels
