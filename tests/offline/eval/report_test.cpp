#include "mixsup/eval/report.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "scenes.hpp"

namespace mixsup::eval {
namespace {

EvalResult cars_only() {
  testing::Scene s = testing::grid(io::ObjectType::car, 41);
  s.det[0].pop_back();  // one missed: R40 97.5, R11 90.91
  return evaluate(std::span<const std::vector<io::Object>>(s.gt),
                  std::span<const std::vector<io::Object>>(s.det), EvalConfig::synthetic());
}

TEST(ReportTest, TableHasEveryClassMetricAndTheMean) {
  const std::string t = format_table(cars_only());
  EXPECT_NE(t.find("4 frames, 40 predictions"), std::string::npos) << t;
  EXPECT_NE(t.find("| Car | 3D | 97.50 | 97.50 | 97.50 | 90.91 | 90.91 | 90.91 | 41/41/41 |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("| Car | BEV |"), std::string::npos);
  // No pedestrians or cyclists: undefined, and the mean is the car's.
  EXPECT_NE(t.find("| Pedestrian | 3D | - | - | - | - | - | - | 0/0/0 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| mean | 3D | 97.50 | 97.50 | 97.50 | 90.91 | 90.91 | 90.91 | |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("difficulty given, detection min height off, DontCare image_box"),
            std::string::npos);
}

TEST(ReportTest, JsonHoldsEveryNumber) {
  const EvalResult r = cars_only();
  const nlohmann::json j = nlohmann::json::parse(to_json(r));
  EXPECT_EQ(j["num_frames"], 4);
  EXPECT_EQ(j["config"]["iou"]["3D"]["Car"], 0.7);
  EXPECT_EQ(j["config"]["detection_min_height"], false);
  const nlohmann::json& c = j["classes"]["Car"]["3D"]["Moderate"];
  EXPECT_DOUBLE_EQ(c["ap_r40"].get<double>(), 97.5);
  EXPECT_EQ(c["num_gt"], 41);
  EXPECT_EQ(c["thresholds"].size(), 40U);
  EXPECT_EQ(c["precision"].size(), 41U);
  EXPECT_EQ(c["tp"].back(), 40);
  EXPECT_EQ(c["fn"].back(), 1);
  EXPECT_TRUE(j["classes"]["Cyclist"]["BEV"]["Hard"]["ap_r11"].is_null());
  EXPECT_DOUBLE_EQ(j["mean"]["BEV"]["Easy"]["ap_r11"].get<double>(), 1000.0 / 11.0);

  const auto file = std::filesystem::path(::testing::TempDir()) / "mixsup_eval_report.json";
  write_json(file, r);
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), to_json(r));
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace mixsup::eval
