#include "mixsup/kitti/velodyne.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

using testing::real_data_dir;

TEST(VelodyneTest, RealScanHasSixteenBytesPerPointAndPlausibleValues) {
  ASSERT_TRUE(testing::real_data_present());
  const auto file = real_data_dir() / "velodyne" / "000000.bin";
  const std::vector<geometry::Point> pts = read_velodyne(file);
  ASSERT_EQ(pts.size() * 16, std::filesystem::file_size(file));
  ASSERT_GT(pts.size(), 100000U);
  std::size_t near = 0;
  for (const auto& p : pts) {
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    ASSERT_GE(p.intensity, 0.0F);
    ASSERT_LE(p.intensity, 1.0F);
    const float r = std::hypot(p.x, p.y);
    near += r < 120.0F ? 1U : 0U;
  }
  EXPECT_EQ(near, pts.size());  // an HDL-64E sees nothing beyond 120 m
}

TEST(VelodyneTest, WriteThenReadIsBitIdentical) {
  testing::ScratchDir dir;
  testing::Rng rng(7);
  std::vector<geometry::Point> pts(1000);
  for (auto& p : pts) {
    p = {rng.uniform_f(-80, 80), rng.uniform_f(-80, 80), rng.uniform_f(-3, 3), rng.uniform_f(0, 1)};
  }
  pts[3].x = -0.0F;  // the sign of zero must survive too
  const auto file = dir.path() / "a.bin";
  write_velodyne(file, pts);
  EXPECT_EQ(std::filesystem::file_size(file), pts.size() * 16);
  const std::vector<geometry::Point> back = read_velodyne(file);
  ASSERT_EQ(back.size(), pts.size());
  EXPECT_EQ(std::memcmp(back.data(), pts.data(), pts.size() * sizeof(geometry::Point)), 0);
}

TEST(VelodyneTest, RealScanRewritesToTheSameBytes) {
  ASSERT_TRUE(testing::real_data_present());
  testing::ScratchDir dir;
  const auto src = real_data_dir() / "velodyne" / "000003.bin";
  const auto dst = dir.path() / "000003.bin";
  write_velodyne(dst, read_velodyne(src));
  std::ifstream a(src, std::ios::binary);
  std::ifstream b(dst, std::ios::binary);
  const std::vector<char> ba((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::vector<char> bb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ba, bb);
}

TEST(VelodyneTest, EmptyFileIsAnEmptyScan) {
  testing::ScratchDir dir;
  const auto file = dir.path() / "empty.bin";
  std::ofstream(file, std::ios::binary).close();
  EXPECT_TRUE(read_velodyne(file).empty());
}

}  // namespace
}  // namespace mixsup::kitti
