#include "mixsup/render/bev.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

namespace mixsup::render {
namespace {

bool same(Rgb a, Rgb b) {
  return a.r == b.r && a.g == b.g && a.b == b.b;
}

io::Frame one_point_frame() {
  io::Frame f;
  f.id = "000000";
  f.points = {{10.0F, 0.0F, -1.0F, 0.5F}, {0.0F, 20.0F, -1.0F, 0.5F}};
  f.instance = {3, -1};
  f.point_class = {io::PointClass::pedestrian, io::PointClass::building};
  return f;
}

TEST(RenderBevTest, ForwardIsUpAndLeftIsLeft) {
  const io::Frame f = one_point_frame();
  const BevView view;  // +-60 m at 10 px/m: 1200 x 1200, sensor at pixel (600, 600)
  const Image img = render_bev(f, view, Colouring::by_class, {});
  ASSERT_EQ(img.width, 1200);
  ASSERT_EQ(img.height, 1200);
  // 10 m ahead: 100 px above the centre; 20 m to the left: 200 px left of it.
  EXPECT_TRUE(same(img.at(600, 500), class_colour(io::PointClass::pedestrian)));
  EXPECT_TRUE(same(img.at(400, 600), class_colour(io::PointClass::building)));
  EXPECT_FALSE(same(img.at(800, 600), class_colour(io::PointClass::building)));
}

TEST(RenderBevTest, BoxesAndClustersAreDrawn) {
  const io::Frame f = one_point_frame();
  io::Object gt;
  gt.type = io::ObjectType::car;
  gt.box = {20.0F, -10.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  io::Object dont_care;
  dont_care.type = io::ObjectType::dont_care;
  dont_care.box = {-20.0F, 0.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  const io::Object objects[] = {gt, dont_care};
  const std::uint32_t ids[] = {0};
  const ClusterOverlay clusters[] = {{io::ObjectClass::pedestrian, ids}};
  const Image img = render_bev(f, BevView{}, Colouring::by_intensity, {objects, clusters, {}, {}});
  // Front-left corner of the car (22, -9): col (60 + 9) * 10, row (60 - 22) * 10.
  const Rgb corner = img.at(690, 380);
  EXPECT_EQ(corner.r, 255);  // ground truth is white
  EXPECT_EQ(corner.g, 255);
  EXPECT_EQ(corner.b, 255);
  // The DontCare row draws nothing at its corner (-18, 1).
  const Rgb dc = img.at(590, 780);
  EXPECT_LT(dc.r, 100);
  // The cluster's point is drawn 3 x 3, brighter than the class colour.
  const Rgb cl = img.at(601, 501);
  EXPECT_GT(cl.r, 250);
}

TEST(RenderBevTest, RejectsImpossibleViews) {
  const io::Frame f = one_point_frame();
  BevView inverted;
  inverted.x_min = 10.0F;
  inverted.x_max = -10.0F;
  EXPECT_THROW((void)render_bev(f, inverted, Colouring::by_class, {}), std::invalid_argument);
  BevView huge;
  huge.pixels_per_metre = 1000.0F;
  EXPECT_THROW((void)render_bev(f, huge, Colouring::by_class, {}), std::invalid_argument);
}

TEST(RenderBevTest, WritesAPng) {
  const io::Frame f = one_point_frame();
  BevView small;
  small.pixels_per_metre = 1.0F;
  const Image img = render_bev(f, small, Colouring::by_height, {});
  const auto path = std::filesystem::temp_directory_path() /
                    ("mixsup_render_test_" + std::to_string(::getpid()) + ".png");
  write_png(path, img);
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::filesystem::remove(path);
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", img), std::runtime_error);
}

}  // namespace
}  // namespace mixsup::render
