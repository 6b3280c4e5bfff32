// The data set layout with synthetic frames: point labels, instance rows, test splits.

#include "mixsup/kitti/dataset.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "mixsup/kitti/format_error.hpp"
#include "mixsup/kitti/image.hpp"

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

namespace fs = std::filesystem;

// Two objects and some clutter: the car's points carry instance 40, the pedestrian's 7, the
// clutter's 99 (not an object).
io::Frame synthetic_frame(const std::string& id) {
  io::Frame f;
  f.id = id;
  f.calib = testing::simple_calib();
  io::Object car;
  car.type = io::ObjectType::car;
  car.box = {12.0F, 1.0F, -0.9F, 3.9F, 1.6F, 1.56F, 0.3F};
  car.instance_id = 40;
  io::Object ped;
  ped.type = io::ObjectType::pedestrian;
  ped.box = {8.0F, -3.0F, -0.8F, 0.8F, 0.6F, 1.73F, -1.0F};
  ped.instance_id = 7;
  f.objects = {car, ped};
  fill_image_fields(f);
  testing::Rng rng(17);
  for (int i = 0; i < 300; ++i) {
    const int kind = i % 3;
    const geometry::Box& b = kind == 0 ? car.box : ped.box;
    geometry::Point p{b.x + rng.uniform_f(-0.2, 0.2), b.y + rng.uniform_f(-0.2, 0.2),
                      b.z + rng.uniform_f(-0.2, 0.2), rng.uniform_f(0, 1)};
    std::int32_t inst = kind == 0 ? 40 : 7;
    io::PointClass cls = kind == 0 ? io::PointClass::car : io::PointClass::pedestrian;
    if (kind == 2) {
      p.x += 20.0F;  // far from both objects
      inst = i % 2 == 0 ? 99 : -1;
      cls = i % 2 == 0 ? io::PointClass::clutter : io::PointClass::road;
    }
    f.points.push_back(p);
    f.instance.push_back(inst);
    f.point_class.push_back(cls);
  }
  return f;
}

TEST(DatasetTest, SyntheticFrameRoundTripsWithPointLabels) {
  testing::ScratchDir dir;
  const io::Frame f = synthetic_frame("000042");
  write_frame(dir.path(), f);
  for (const char* sub : {"velodyne/000042.bin", "calib/000042.txt", "label_2/000042.txt",
                          "point_labels/000042.bin"}) {
    EXPECT_TRUE(fs::exists(dir.path() / sub)) << sub;
  }
  EXPECT_EQ(fs::file_size(dir.path() / "point_labels/000042.bin"), f.points.size() * 5);
  const io::Frame b = read_frame(dir.path(), "000042");
  ASSERT_TRUE(b.has_point_labels());
  ASSERT_EQ(b.objects.size(), 2U);
  EXPECT_EQ(b.objects[0].instance_id, 0);  // instances are label rows on disk
  EXPECT_EQ(b.objects[1].instance_id, 1);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const std::int32_t want = f.instance[i] == 40 ? 0 : f.instance[i] == 7 ? 1 : -1;
    ASSERT_EQ(b.instance[i], want) << i;
    ASSERT_EQ(b.point_class[i], f.point_class[i]) << i;
  }
  EXPECT_EQ(b.objects[0].num_points, 100);  // counted by instance
  EXPECT_EQ(b.objects[1].num_points, 100);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(testing::objects_identical(b.objects[k], f.objects[k], true)) << k;
  }
  // Written again, the frame reads back the same: the row numbering is a fixed point.
  testing::ScratchDir again;
  write_frame(again.path(), b);
  const io::Frame c = read_frame(again.path(), "000042");
  EXPECT_EQ(c.instance, b.instance);
  EXPECT_EQ(c.objects[1].num_points, 100);
}

TEST(DatasetTest, WithoutPointLabelsPointsAreCountedInsideBoxes) {
  testing::ScratchDir dir;
  io::Frame f = synthetic_frame("000001");
  f.instance.clear();
  f.point_class.clear();
  write_frame(dir.path(), f);
  EXPECT_FALSE(fs::exists(dir.path() / "point_labels"));
  const io::Frame b = read_frame(dir.path(), "000001");
  EXPECT_FALSE(b.has_point_labels());
  EXPECT_EQ(b.objects[0].instance_id, -1);
  // The pedestrian's 0.6 m wide box holds the points within 0.2 m of its centre.
  EXPECT_EQ(b.objects[0].num_points, 100);
  EXPECT_EQ(b.objects[1].num_points, 100);
}

TEST(DatasetTest, TestSplitWithoutLabelsHasNoObjects) {
  testing::ScratchDir dir;
  io::Frame f = synthetic_frame("000003");
  write_frame(dir.path(), f);
  fs::remove_all(dir.path() / "label_2");
  fs::remove_all(dir.path() / "point_labels");
  const io::Frame b = read_frame(dir.path(), "000003");
  EXPECT_TRUE(b.objects.empty());
  EXPECT_TRUE(b.calib.has_value());
  EXPECT_EQ(b.points.size(), f.points.size());
}

TEST(DatasetTest, FramesAreListedInOrderAndOnlyBinFilesCount) {
  testing::ScratchDir dir;
  for (const char* id : {"000010", "000002", "000007"}) {
    io::Frame f;
    f.id = id;
    f.points.resize(1);
    write_frame(dir.path(), f);
  }
  std::ofstream(dir.path() / "velodyne" / "notes.txt") << "x";
  EXPECT_EQ(list_frames(dir.path()), (std::vector<std::string>{"000002", "000007", "000010"}));
  EXPECT_THROW((void)list_frames(dir.path() / "missing"), FileError);
}

TEST(DatasetTest, WritingRefusesObjectsWithoutCalibAndBadIds) {
  testing::ScratchDir dir;
  io::Frame f = synthetic_frame("000004");
  f.calib.reset();
  EXPECT_THROW(write_frame(dir.path(), f), std::invalid_argument);
  f = synthetic_frame("../escape");
  EXPECT_THROW(write_frame(dir.path(), f), std::invalid_argument);
  f = synthetic_frame("000005");
  f.objects[1].instance_id = 40;
  EXPECT_THROW(write_frame(dir.path(), f), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "velodyne"));  // nothing half-written
}

}  // namespace
}  // namespace mixsup::kitti
