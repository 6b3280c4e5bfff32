// Every malformed input gives an error that names the file and, for text, the line.

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/kitti/calib.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/format_error.hpp"
#include "mixsup/kitti/label.hpp"
#include "mixsup/kitti/velodyne.hpp"

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& f, const std::string& text) {
  std::ofstream(f, std::ios::binary) << text;
}

// Runs fn, expects a FormatError, and returns its message for the caller's checks.
template <typename Fn>
std::string format_error_of(Fn fn) {
  try {
    fn();
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no FormatError";
  return {};
}

constexpr const char* kGoodRow =
    "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n";

class MalformedTest : public ::testing::Test {
 protected:
  testing::ScratchDir dir_;
  io::Calib calib_ = testing::simple_calib();
};

TEST_F(MalformedTest, ShortVelodyneFile) {
  const fs::path f = dir_.path() / "short_scan.bin";
  write(f, std::string(10, '\0'));
  const std::string m = format_error_of([&] { (void)read_velodyne(f); });
  EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  EXPECT_NE(m.find("10 bytes"), std::string::npos) << m;
  EXPECT_NE(m.find("multiple of 16"), std::string::npos) << m;
}

TEST_F(MalformedTest, OddSizeVelodyneFile) {
  const fs::path f = dir_.path() / "odd_scan.bin";
  write(f, std::string(16 * 3 + 7, '\0'));
  const std::string m = format_error_of([&] { (void)read_velodyne(f); });
  EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  EXPECT_NE(m.find("55 bytes"), std::string::npos) << m;
}

TEST_F(MalformedTest, MissingVelodyneFileIsAFileError) {
  const fs::path f = dir_.path() / "nowhere.bin";
  try {
    (void)read_velodyne(f);
    FAIL() << "no error";
  } catch (const FormatError&) {
    FAIL() << "a missing file is not a format error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere.bin"), std::string::npos);
  }
}

TEST_F(MalformedTest, LabelWithABadFloat) {
  const fs::path f = dir_.path() / "bad_float.txt";
  write(f, std::string(kGoodRow) + "\n" +
               "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.3x9 58.49 "
               "1.57\n");
  const std::string m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find(f.string() + ":3:"), std::string::npos) << m;  // the blank line counts
  EXPECT_NE(m.find("column 13 (y)"), std::string::npos) << m;
  EXPECT_NE(m.find("bad float '2.3x9'"), std::string::npos) << m;
}

TEST_F(MalformedTest, LabelWithNanOrBadIntegerIsRejected) {
  const fs::path f = dir_.path() / "nan.txt";
  write(f, "Car 0.00 0 nan 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n");
  std::string m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find("nan.txt:1: column 4 (alpha): bad float 'nan'"), std::string::npos) << m;
  write(f, "Car 0.00 0.5 1 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n");
  m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find("nan.txt:1: column 3 (occluded): bad integer '0.5'"), std::string::npos) << m;
}

TEST_F(MalformedTest, LabelWithTheWrongColumnCount) {
  const fs::path f = dir_.path() / "columns.txt";
  write(f, std::string(kGoodRow) + kGoodRow + "Car 0.00 0 1.85 387.63 181.54 423.81\n");
  const std::string m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find(f.string() + ":3:"), std::string::npos) << m;
  EXPECT_NE(m.find("found 7"), std::string::npos) << m;
}

TEST_F(MalformedTest, LabelWithAnUnknownType) {
  const fs::path f = dir_.path() / "type.txt";
  write(f, "Bus 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n");
  const std::string m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find(f.string() + ":1:"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown object type 'Bus'"), std::string::npos) << m;
}

TEST_F(MalformedTest, LabelWithANonPositiveSize) {
  const fs::path f = dir_.path() / "size.txt";
  write(f, "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 0 3.69 -16.53 2.39 58.49 1.57\n");
  const std::string m = format_error_of([&] { (void)read_label_file(f, calib_); });
  EXPECT_NE(m.find("size.txt:1: dimensions h w l must be positive"), std::string::npos) << m;
}

std::string calib_text(bool with_tr) {
  std::string t =
      "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n"
      "P2: 7.070493e+02 0 6.040814e+02 4.575831e+01 0 7.070493e+02 1.805066e+02 -3.454157e-01 "
      "0 0 1 4.981016e-03\n"
      "R0_rect: 1 0 0 0 1 0 0 0 1\n";
  if (with_tr) {
    t += "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
  }
  return t;
}

TEST_F(MalformedTest, CalibMissingTrVeloToCam) {
  const fs::path f = dir_.path() / "no_tr.txt";
  write(f, calib_text(false));
  const std::string m = format_error_of([&] { (void)read_calib_file(f); });
  EXPECT_NE(m.find(f.string()), std::string::npos) << m;
  EXPECT_NE(m.find("missing required key Tr_velo_to_cam"), std::string::npos) << m;
  write(f, calib_text(true));
  EXPECT_NO_THROW((void)read_calib_file(f));
}

TEST_F(MalformedTest, CalibWithABadNumberOrCount) {
  const fs::path f = dir_.path() / "bad_calib.txt";
  write(f, calib_text(true) + "Tr_imu_to_velo: 1 0 0 0 0 1 0 0 0 0 1 zero\n");
  std::string m = format_error_of([&] { (void)read_calib_file(f); });
  EXPECT_NE(m.find("bad_calib.txt:5: key Tr_imu_to_velo value 12: bad number 'zero'"),
            std::string::npos)
      << m;
  write(f, "P2: 1 2 3\n" + calib_text(true));
  m = format_error_of([&] { (void)read_calib_file(f); });
  EXPECT_NE(m.find("bad_calib.txt:1: key P2 needs 12 values, found 3"), std::string::npos) << m;
  write(f, calib_text(true) + "R0_rect: 1 0 0 0 1 0 0 0 1\n");
  m = format_error_of([&] { (void)read_calib_file(f); });
  EXPECT_NE(m.find("bad_calib.txt:5: key R0_rect repeats line 3"), std::string::npos) << m;
  write(f, "this is not a calib\n");
  m = format_error_of([&] { (void)read_calib_file(f); });
  EXPECT_NE(m.find("bad_calib.txt:1: expected 'KEY: values'"), std::string::npos) << m;
}

TEST_F(MalformedTest, PointLabelsThatDoNotFitTheirFrame) {
  const fs::path d = dir_.path() / "set";
  io::Frame f;
  f.id = "000000";
  f.points.resize(4);
  f.calib = calib_;
  write_frame(d, f);
  const fs::path pl = d / "point_labels" / "000000.bin";
  fs::create_directories(pl.parent_path());
  write(pl, std::string(12, '\0'));
  std::string m = format_error_of([&] { (void)read_frame(d, "000000"); });
  EXPECT_NE(m.find(pl.string()), std::string::npos) << m;
  EXPECT_NE(m.find("multiple of 5"), std::string::npos) << m;
  write(pl, std::string(15, '\0'));  // 3 points for a 4-point scan
  m = format_error_of([&] { (void)read_frame(d, "000000"); });
  EXPECT_NE(m.find("holds 3 points"), std::string::npos) << m;
  std::string bytes(20, '\0');
  bytes[5 * 2 + 4] = 12;  // the third point's class is out of range
  write(pl, bytes);
  m = format_error_of([&] { (void)read_frame(d, "000000"); });
  EXPECT_NE(m.find("point 2: class 12"), std::string::npos) << m;
  bytes.assign(20, '\0');  // every point names label row 0, but there are no rows
  write(pl, bytes);
  m = format_error_of([&] { (void)read_frame(d, "000000"); });
  EXPECT_NE(m.find("point 0 names label row 0"), std::string::npos) << m;
}

TEST_F(MalformedTest, LabelsWithoutACalibrationAreRefused) {
  const fs::path d = dir_.path() / "set";
  io::Frame f;
  f.id = "000001";
  f.points.resize(2);
  write_frame(d, f);
  fs::create_directories(d / "label_2");
  write(d / "label_2" / "000001.txt", kGoodRow);
  try {
    (void)read_frame(d, "000001");
    FAIL() << "no error";
  } catch (const FileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("label_2/000001.txt"), std::string::npos) << m;
    EXPECT_NE(m.find("calib/000001.txt"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace mixsup::kitti
