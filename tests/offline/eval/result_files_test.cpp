#include "mixsup/eval/result_files.hpp"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/eval/evaluate.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/format_error.hpp"
#include "mixsup/kitti/image.hpp"

#include "scenes.hpp"

namespace mixsup::eval {
namespace {

// KITTI's calib of frame 000000 (training), rounded: the camera looks along LiDAR +x.
io::Calib calib() {
  io::Calib c;
  c.p2 << 707.0493, 0.0, 604.0814, 45.75831, 0.0, 707.0493, 180.5066, -0.3454157, 0.0, 0.0, 1.0,
      0.004981016;
  c.r0_rect << 0.9999128, 0.01009263, -0.008511932, -0.01012729, 0.9999406, -0.004037671,
      0.008470675, 0.004123522, 0.9999556;
  c.tr_velo_to_cam << 0.0006927964, -0.9999722, -0.002757829, -0.02457729, -0.001162982,
      0.002749836, -0.9999955, -0.06127237, 0.9999991, 0.0006959003, -0.001161065, -0.3321029;
  return c;
}

std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::path(::testing::TempDir()) / ("mixsup_eval_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(ResultFilesTest, WriteThenReadGivesTheSameDetections) {
  const auto dir = fresh_dir("round_trip");
  const std::vector<std::string> ids{"000000", "000001", "000002"};
  const std::vector<std::optional<io::Calib>> calibs{calib(), calib(), std::nullopt};
  std::vector<std::vector<io::Object>> preds(3);
  preds[0].push_back(testing::detection(testing::object(io::ObjectType::car, 12.0F, 1.5F), 0.87F));
  preds[0].push_back(
      testing::detection(testing::object(io::ObjectType::pedestrian, 8.0F, -2.0F), 0.25F));
  // Behind the camera: written, with an empty 2-D box.
  preds[0].push_back(
      testing::detection(testing::object(io::ObjectType::cyclist, -9.0F, 0.5F), 0.5F));
  write_result_folder(dir, ids, calibs, preds);
  for (const auto& id : ids) {
    EXPECT_TRUE(std::filesystem::exists(dir / (id + ".txt"))) << id;
  }
  std::ofstream(dir / "999999.txt") << "";

  const ResultFolder back = read_result_folder(dir, ids, calibs);
  ASSERT_EQ(back.predictions.size(), 3U);
  EXPECT_EQ(back.missing_files, 0U);
  EXPECT_EQ(back.unmatched_files, (std::vector<std::string>{"999999"}));
  ASSERT_EQ(back.predictions[0].size(), 3U);
  EXPECT_TRUE(back.predictions[1].empty());
  for (std::size_t k = 0; k < 3; ++k) {
    const io::Object& a = preds[0][k];
    const io::Object& b = back.predictions[0][k];
    EXPECT_EQ(b.type, a.type);
    EXPECT_EQ(b.score, a.score);
    EXPECT_EQ(b.box.x, a.box.x);
    EXPECT_EQ(b.box.y, a.box.y);
    EXPECT_EQ(b.box.z, a.box.z);
    EXPECT_EQ(b.box.l, a.box.l);
    EXPECT_EQ(b.box.yaw, a.box.yaw);
  }
  // The projected 2-D box: a car 12 m ahead is in the image and tall; the cyclist behind is not.
  const auto& car = back.predictions[0][0].bbox2d;
  EXPECT_GT(car[3] - car[1], 40.0F);
  EXPECT_GT(car[0], 0.0F);
  EXPECT_EQ(back.predictions[0][2].bbox2d, (std::array<float, 4>{0, 0, 0, 0}));
  // The file has 16 columns per row, score last.
  std::ifstream in(dir / "000000.txt");
  std::string type;
  std::vector<std::string> cols;
  for (std::string w; cols.size() < 16 && in >> w;) {
    cols.push_back(w);
  }
  ASSERT_EQ(cols.size(), 16U);
  EXPECT_EQ(cols[0], "Car");
  EXPECT_EQ(cols[15], "0.87");
}

TEST(ResultFilesTest, AMissingFileIsNoDetections) {
  const auto dir = fresh_dir("missing");
  const std::vector<std::string> ids{"000000", "000001"};
  const std::vector<std::optional<io::Calib>> calibs{calib(), calib()};
  std::vector<std::vector<io::Object>> preds(1);
  preds[0].push_back(testing::detection(testing::object(io::ObjectType::car, 12.0F, 1.5F), 0.9F));
  write_result_file(dir / "000001.txt", preds[0], calib());
  const ResultFolder back = read_result_folder(dir, ids, calibs);
  EXPECT_EQ(back.missing_files, 1U);
  EXPECT_TRUE(back.predictions[0].empty());
  EXPECT_EQ(back.predictions[1].size(), 1U);
}

TEST(ResultFilesTest, ErrorsNameTheFile) {
  const auto dir = fresh_dir("errors");
  const std::vector<std::string> ids{"000000"};
  EXPECT_THROW((void)read_result_folder(dir / "nope", ids, std::vector{std::optional(calib())}),
               kitti::FileError);
  std::ofstream(dir / "000000.txt") << "Car 0 0 0 1 2 3 4 1.5 1.6 3.9 1 2 3\n";
  try {
    (void)read_result_folder(dir, ids, std::vector{std::optional(calib())});
    FAIL() << "a 14-column row was accepted";
  } catch (const kitti::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("000000.txt:1"), std::string::npos) << e.what();
  }
  // Rows for a frame without calib cannot be placed.
  std::ofstream(dir / "000000.txt") << "Car 0 0 0 1 2 3 4 1.5 1.6 3.9 1 2 3 0 0.5\n";
  EXPECT_THROW(
      (void)read_result_folder(dir, ids, std::vector<std::optional<io::Calib>>{std::nullopt}),
      kitti::FormatError);
  std::vector<std::vector<io::Object>> preds(1);
  preds[0].push_back(testing::detection(testing::object(io::ObjectType::car, 12.0F, 1.5F), 0.9F));
  EXPECT_THROW(
      write_result_folder(dir, ids, std::vector<std::optional<io::Calib>>{std::nullopt}, preds),
      std::invalid_argument);
}

TEST(ResultFilesTest, GroundTruthFromADataSetEvaluatesItsOwnLabelsAt100) {
  // 41 cars in front of the camera over 3 frames, written as a data set; its own labels read
  // back as predictions through result files score 100 under KITTI's rules.
  const auto data = fresh_dir("dataset");
  const auto results = fresh_dir("dataset_results");
  for (int f = 0; f < 3; ++f) {
    io::Frame frame;
    frame.id = "00000" + std::to_string(f);
    frame.calib = calib();
    frame.points.push_back({1.0F, 0.0F, 0.0F, 0.0F});
    for (int k = 0; k < 14; ++k) {
      if (f * 14 + k >= 41) {
        break;
      }
      io::Object o = testing::object(io::ObjectType::car, 8.0F + 4.5F * static_cast<float>(k),
                                     (k % 2 == 0 ? 3.0F : -3.0F));
      o.occlusion = 0;
      frame.objects.push_back(o);
    }
    kitti::fill_image_fields(frame);
    kitti::write_frame(data, frame);
  }
  const GroundTruth gt = load_ground_truth(data);
  ASSERT_EQ(gt.ids.size(), 3U);
  std::vector<std::vector<io::Object>> preds = gt.objects;
  float score = 1.0F;
  for (auto& frame : preds) {
    for (io::Object& o : frame) {
      o.score = score -= 0.01F;
    }
  }
  write_result_folder(results, gt.ids, gt.calibs, preds);
  const ResultFolder back = read_result_folder(results, gt.ids, gt.calibs);
  const EvalResult r =
      evaluate(std::span<const std::vector<io::Object>>(gt.objects),
               std::span<const std::vector<io::Object>>(back.predictions), EvalConfig::kitti());
  const Curve& c = r.of(io::ObjectClass::car).curve(Metric::box3d, io::Difficulty::hard);
  // Some far cars are lower than 25 px or cut by the image edge: ignored, not missed.
  EXPECT_GT(c.num_gt, 0U);
  EXPECT_EQ(c.counts.back().fn, 0U);
  EXPECT_EQ(c.counts.back().fp, 0U);
  EXPECT_EQ(c.num_gt + c.num_ignored_gt, 41U);
}

}  // namespace
}  // namespace mixsup::eval
