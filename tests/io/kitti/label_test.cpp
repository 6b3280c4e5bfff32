#include "mixsup/kitti/label.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/kitti/calib.hpp"

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

using testing::real_data_dir;
constexpr double kPiD = std::numbers::pi;

io::Calib real_calib(const char* id) {
  return read_calib_file(real_data_dir() / "calib" / (std::string(id) + ".txt")).calib();
}

double angle_diff(double a, double b) {
  return std::remainder(a - b, 2.0 * kPiD);
}

TEST(LabelConversionTest, HandCheckedCase) {
  // Camera bottom centre (1, 2, 10), i.e. 10 m ahead, 1 m right, 2 m below the camera; a
  // rotation_y of 0 heads along camera +x, which is LiDAR -y.
  const io::Calib c = testing::simple_calib();
  const CameraBox cam{1.0, 2.0, 10.0, 1.5F, 1.6F, 3.9F, 0.0};
  const geometry::Box b = camera_to_lidar(cam, c);
  EXPECT_FLOAT_EQ(b.x, 10.0F);
  EXPECT_FLOAT_EQ(b.y, -1.0F);
  EXPECT_FLOAT_EQ(b.z, -2.0F + 0.75F);  // raised from the bottom to the centre
  EXPECT_EQ(b.l, 3.9F);
  EXPECT_EQ(b.w, 1.6F);
  EXPECT_EQ(b.h, 1.5F);
  EXPECT_FLOAT_EQ(b.yaw, static_cast<float>(-kPiD / 2));
  // rotation_y = -pi/2 heads along camera +z, forward: yaw 0.
  const CameraBox forward{0.0, 1.0, 5.0, 1.0F, 1.0F, 1.0F, -kPiD / 2};
  EXPECT_NEAR(camera_to_lidar(forward, c).yaw, 0.0F, 1e-7F);
  const CameraBox left{0.0, 1.0, 5.0, 1.0F, 1.0F, 1.0F, kPiD};  // camera -x = LiDAR +y
  EXPECT_NEAR(camera_to_lidar(left, c).yaw, static_cast<float>(kPiD / 2), 1e-6F);

  const CameraBox back = lidar_to_camera(b, c);
  EXPECT_NEAR(back.x, 1.0, 1e-6);
  EXPECT_NEAR(back.y, 2.0, 1e-6);
  EXPECT_NEAR(back.z, 10.0, 1e-6);
  EXPECT_NEAR(back.rotation_y, 0.0, 1e-6);
}

TEST(LabelConversionTest, CameraAndLidarRoundTripWithin1em5OnARealCalib) {
  ASSERT_TRUE(testing::real_data_present());
  const io::Calib c = real_calib("000004");
  testing::Rng rng(3);
  for (int i = 0; i < 2000; ++i) {
    const geometry::Box b{rng.uniform_f(0, 70),      rng.uniform_f(-40, 40), rng.uniform_f(-3, 1),
                          rng.uniform_f(0.3, 12),    rng.uniform_f(0.3, 3),  rng.uniform_f(0.5, 4),
                          rng.uniform_f(-kPiD, kPiD)};
    const geometry::Box back = camera_to_lidar(lidar_to_camera(b, c), c);
    EXPECT_NEAR(back.x, b.x, 1e-5);
    EXPECT_NEAR(back.y, b.y, 1e-5);
    EXPECT_NEAR(back.z, b.z, 1e-5);
    EXPECT_NEAR(angle_diff(back.yaw, b.yaw), 0.0, 1e-5);
    EXPECT_EQ(back.l, b.l);

    const CameraBox cam{
        rng.uniform(-30, 30),    rng.uniform(-1, 3), rng.uniform(1, 70), 1.5F, 1.6F, 3.9F,
        rng.uniform(-kPiD, kPiD)};
    const CameraBox cb = lidar_to_camera(camera_to_lidar(cam, c), c);
    EXPECT_NEAR(cb.x, cam.x, 1e-5);
    EXPECT_NEAR(cb.y, cam.y, 1e-5);
    EXPECT_NEAR(cb.z, cam.z, 1e-5);
    EXPECT_NEAR(angle_diff(cb.rotation_y, cam.rotation_y), 0.0, 1e-5);
  }
}

TEST(LabelConversionTest, RealCalibIsNearlyTheAxisPermutation) {
  // In KITTI the camera looks along the LiDAR's +x: a real label 8.41 m ahead of the camera is
  // about 8.7 m ahead of the LiDAR, camera x (right) is LiDAR -y, and the LiDAR sits 0.08 m
  // above the camera.
  ASSERT_TRUE(testing::real_data_present());
  const io::Calib c = real_calib("000000");
  const geometry::Box b = camera_to_lidar({1.84, 1.47, 8.41, 1.89F, 0.48F, 1.20F, 0.01}, c);
  EXPECT_NEAR(b.x, 8.41 + 0.27, 0.1);
  EXPECT_NEAR(b.y, -1.84, 0.1);
  EXPECT_NEAR(b.z, -1.47 - 0.08 + 1.89 / 2, 0.1);
  EXPECT_NEAR(b.yaw, -0.01 - kPiD / 2, 0.02);
}

std::vector<io::Object> random_objects(testing::Rng& rng, int n) {
  std::vector<io::Object> objs;
  for (int i = 0; i < n; ++i) {
    io::Object o;
    o.type = static_cast<io::ObjectType>(rng.bits() % 9U);
    o.truncation = rng.uniform_f(0, 1);
    o.occlusion = static_cast<int>(rng.bits() % 4U);
    o.alpha = rng.uniform_f(-kPiD, kPiD);
    o.bbox2d = {rng.uniform_f(0, 600), rng.uniform_f(0, 180), rng.uniform_f(600, 1241),
                rng.uniform_f(180, 374)};
    o.score = rng.uniform_f(0, 1);
    if (o.type == io::ObjectType::dont_care) {
      o.truncation = -1.0F;
      o.occlusion = -1;
      o.alpha = -10.0F;
    } else {
      o.box = {rng.uniform_f(0, 70),
               rng.uniform_f(-40, 40),
               rng.uniform_f(-3, 1),
               rng.uniform_f(0.3, 12),
               rng.uniform_f(0.3, 3),
               rng.uniform_f(0.5, 4),
               geometry::normalize_yaw(rng.uniform_f(-kPiD, kPiD))};
    }
    objs.push_back(o);
  }
  // Awkward values: yaw at the wrap, small offsets, an exact integer position.
  objs[0].type = io::ObjectType::car;
  objs[0].box = {10.0F, 2.0F, -1.0F, 4.0F, 1.6F, 1.5F, std::numbers::pi_v<float>};
  objs[1].type = io::ObjectType::pedestrian;
  objs[1].box = {5.5F, -0.001F, -0.9F, 0.8F, 0.6F, 1.7F, -3.14159F};
  objs[2].type = io::ObjectType::cyclist;  // exact zeros, which the transforms smear to 1e-17
  objs[2].box = {10.0F, 0.0F, 0.0F, 1.8F, 0.6F, 1.7F, 0.0F};
  objs[3].type = io::ObjectType::van;
  objs[3].box = {0.0F, 0.0F, 0.0F, 5.0F, 2.0F, 2.0F, 1e-6F};
  objs[4].type = io::ObjectType::car;
  objs[4].box = {1e-6F, -1e-7F, 1e-5F, 4.0F, 1.6F, 1.5F, -1e-5F};
  return objs;
}

TEST(LabelFileTest, WriteThenReadIsBitIdentical) {
  ASSERT_TRUE(testing::real_data_present());
  testing::ScratchDir dir;
  testing::Rng rng(5);
  for (const char* id : {"000000", "000003"}) {
    const io::Calib c = real_calib(id);
    const std::vector<io::Object> objs = random_objects(rng, 300);
    for (const bool with_score : {false, true}) {
      const auto f = dir.path() / (std::string(id) + (with_score ? "s" : "") + ".txt");
      write_label_file(f, objs, c, {.with_score = with_score});
      const std::vector<io::Object> back = read_label_file(f, c);
      ASSERT_EQ(back.size(), objs.size());
      for (std::size_t i = 0; i < objs.size(); ++i) {
        EXPECT_TRUE(testing::objects_identical(back[i], objs[i], with_score)) << id << " row " << i;
        if (!with_score) {
          EXPECT_EQ(back[i].score, 1.0F);  // ground truth
        }
      }
    }
  }
}

TEST(LabelFileTest, RealLabelsRewriteToIdenticalObjectsAndKeepShortSpellings) {
  ASSERT_TRUE(testing::real_data_present());
  testing::ScratchDir dir;
  for (const char* id : {"000000", "000001", "000002", "000003", "000004", "000005"}) {
    const io::Calib c = real_calib(id);
    const std::vector<io::Object> objs =
        read_label_file(real_data_dir() / "label_2" / (std::string(id) + ".txt"), c);
    const auto f = dir.path() / (std::string(id) + ".txt");
    write_label_file(f, objs, c);
    const std::vector<io::Object> back = read_label_file(f, c);
    ASSERT_EQ(back.size(), objs.size());
    for (std::size_t i = 0; i < objs.size(); ++i) {
      EXPECT_TRUE(testing::objects_identical(back[i], objs[i], true)) << id << " row " << i;
    }
  }
  // 000000's pedestrian: 2-D fields as written, the location spelled as short as it reads.
  std::ifstream in(dir.path() / "000000.txt");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "Pedestrian 0 0 -0.2 712.4 143 810.73 307.92 1.89 0.48 1.2 1.84 1.47 8.41 0.01");
}

TEST(LabelFileTest, DontCareRowsAreKeptWithTheirImageBox) {
  ASSERT_TRUE(testing::real_data_present());
  const std::vector<io::Object> objs =
      read_label_file(real_data_dir() / "label_2" / "000001.txt", real_calib("000001"));
  ASSERT_EQ(objs.size(), 7U);
  EXPECT_EQ(objs[3].type, io::ObjectType::dont_care);
  EXPECT_EQ(objs[3].bbox2d[0], 503.89F);
  EXPECT_EQ(objs[3].bbox2d[3], 190.13F);
  EXPECT_EQ(objs[3].occlusion, -1);
  EXPECT_EQ(objs[3].box.l, 0.0F);  // unused
  EXPECT_EQ(objs[2].type, io::ObjectType::cyclist);
  EXPECT_EQ(objs[2].occlusion, 3);
}

}  // namespace
}  // namespace mixsup::kitti
