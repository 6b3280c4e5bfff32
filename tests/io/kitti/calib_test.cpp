#include "mixsup/kitti/calib.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

using testing::real_data_dir;

bool identical(const CalibFile& a, const CalibFile& b) {
  for (std::size_t i = 0; i < 4; ++i) {
    if (a.p[i].has_value() != b.p[i].has_value() || (a.p[i] && *a.p[i] != *b.p[i])) {
      return false;
    }
  }
  return a.r0_rect == b.r0_rect && a.tr_velo_to_cam == b.tr_velo_to_cam &&
         a.tr_imu_to_velo.has_value() == b.tr_imu_to_velo.has_value() &&
         (!a.tr_imu_to_velo || *a.tr_imu_to_velo == *b.tr_imu_to_velo);
}

TEST(CalibTest, ReadsEveryKeyOfARealFile) {
  ASSERT_TRUE(testing::real_data_present());
  const CalibFile c = read_calib_file(real_data_dir() / "calib" / "000000.txt");
  for (std::size_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(c.p[i].has_value()) << "P" << i;
  }
  ASSERT_TRUE(c.tr_imu_to_velo.has_value());
  EXPECT_EQ((*c.p[2])(0, 0), 707.0493);
  EXPECT_EQ((*c.p[2])(1, 3), -0.3454157);
  EXPECT_EQ((*c.p[1])(0, 3), -379.7842);
  EXPECT_EQ(c.r0_rect(0, 1), 0.01009263);
  EXPECT_EQ(c.tr_velo_to_cam(2, 3), -0.3321029);
  EXPECT_EQ((*c.tr_imu_to_velo)(0, 3), -0.8086759);
  const io::Calib calib = c.calib();
  EXPECT_EQ(calib.p2, *c.p[2]);
  EXPECT_EQ(calib.tr_velo_to_cam, c.tr_velo_to_cam);
}

TEST(CalibTest, WriteThenReadIsBitIdenticalForEveryRealFile) {
  ASSERT_TRUE(testing::real_data_present());
  testing::ScratchDir dir;
  for (const char* id : {"000000", "000001", "000002", "000003", "000004", "000005"}) {
    const CalibFile c = read_calib_file(real_data_dir() / "calib" / (std::string(id) + ".txt"));
    const auto out = dir.path() / (std::string(id) + ".txt");
    write_calib_file(out, c);
    EXPECT_TRUE(identical(read_calib_file(out), c)) << id;
  }
}

TEST(CalibTest, AwkwardDoublesSurviveTheTextRoundTrip) {
  testing::ScratchDir dir;
  testing::Rng rng(11);
  CalibFile c = CalibFile::from(testing::simple_calib());
  c.p[0].reset();
  for (Eigen::Index i = 0; i < 12; ++i) {
    c.tr_velo_to_cam(i / 4, i % 4) = rng.uniform(-1, 1) * std::pow(10.0, rng.uniform(-20, 20));
  }
  c.r0_rect(1, 2) = 1.0 / 3.0;
  c.r0_rect(2, 1) = -5e-324;  // the smallest subnormal
  const auto out = dir.path() / "c.txt";
  write_calib_file(out, c);
  const CalibFile back = read_calib_file(out);
  EXPECT_FALSE(back.p[0].has_value());
  EXPECT_FALSE(back.tr_imu_to_velo.has_value());
  EXPECT_TRUE(identical(back, c));
}

TEST(CalibTest, SingleCameraCalibPutsP2OnTheThirdLine) {
  testing::ScratchDir dir;
  const io::Calib calib = testing::simple_calib();
  const auto out = dir.path() / "c.txt";
  write_calib_file(out, CalibFile::from(calib));
  std::ifstream in(out);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 6U);  // P0..P3, R0_rect, Tr_velo_to_cam
  EXPECT_EQ(lines[2].rfind("P2: 7e+02 0e+00 6e+02 0e+00", 0), 0U) << lines[2];
  EXPECT_EQ(lines[4].rfind("R0_rect: 1e+00 0e+00", 0), 0U) << lines[4];
  const io::Calib back = read_calib_file(out).calib();
  EXPECT_EQ(back.p2, calib.p2);
  EXPECT_EQ(back.r0_rect, calib.r0_rect);
  EXPECT_EQ(back.tr_velo_to_cam, calib.tr_velo_to_cam);
}

TEST(CalibTest, TrackingSpellingsAndExtraKeysAreAccepted) {
  testing::ScratchDir dir;
  const auto f = dir.path() / "tracking.txt";
  std::ofstream(f) << "P2: 1 0 0 0 0 1 0 0 0 0 1 0\n"
                   << "calib_time: 09-Jan-2012 13:57:47\n"
                   << "\n"
                   << "R_rect: 1 0 0 0 1 0 0 0 1\n"
                   << "Tr_velo_cam: 0 -1 0 0.5 0 0 -1 0 1 0 0 0\n";
  const CalibFile c = read_calib_file(f);
  EXPECT_EQ(c.tr_velo_to_cam(0, 3), 0.5);
  EXPECT_FALSE(c.p[0].has_value());
}

TEST(CalibTest, HandCheckedTransforms) {
  const io::Calib c = testing::simple_calib();
  const Eigen::Vector3d rect = velo_to_rect(c, {10.0, -1.0, -2.0});
  EXPECT_NEAR(rect.x(), 1.0, 1e-12);  // right of the camera = LiDAR -y
  EXPECT_NEAR(rect.y(), 2.0, 1e-12);  // below = LiDAR -z
  EXPECT_NEAR(rect.z(), 10.0, 1e-12);
  const Eigen::Vector3d velo = rect_to_velo(c, rect);
  EXPECT_NEAR((velo - Eigen::Vector3d(10.0, -1.0, -2.0)).norm(), 0.0, 1e-12);
  const Eigen::Vector2d px = project_to_image(c, rect);
  EXPECT_NEAR(px.x(), 600.0 + 700.0 * 1.0 / 10.0, 1e-9);
  EXPECT_NEAR(px.y(), 180.0 + 700.0 * 2.0 / 10.0, 1e-9);
}

TEST(CalibTest, RealTransformsAreInverses) {
  ASSERT_TRUE(testing::real_data_present());
  const io::Calib c = read_calib_file(real_data_dir() / "calib" / "000002.txt").calib();
  const Eigen::Matrix4d m = velo_to_rect_matrix(c) * rect_to_velo_matrix(c);
  EXPECT_LT((m - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // The LiDAR sits some 0.3 m behind and 0.08 m above camera 0 (KITTI's set-up).
  const Eigen::Vector3d lidar_in_rect = velo_to_rect(c, Eigen::Vector3d::Zero());
  EXPECT_NEAR(lidar_in_rect.z(), -0.3, 0.1);
  EXPECT_NEAR(lidar_in_rect.y(), -0.08, 0.05);
}

}  // namespace
}  // namespace mixsup::kitti
