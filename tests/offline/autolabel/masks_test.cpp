#include "mixsup/autolabel/masks.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace mixsup::autolabel {
namespace {

namespace fs = std::filesystem;

class MasksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mixsup_masks_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static MaskImage sample() {
    MaskImage m(7, 4);
    for (int u = 1; u < 4; ++u) {
      m.mask[m.index(u, 1)] = 300;  // above 255: needs the 16 bits
      m.cls[m.index(u, 1)] = mask_class_code(io::ObjectType::car);
    }
    m.mask[m.index(6, 3)] = 2;
    m.cls[m.index(6, 3)] = mask_class_code(io::ObjectType::pedestrian);
    return m;
  }

  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const MaskError& e) {
      return e.what();
    }
    return "no error";
  }

  fs::path dir_;
};

TEST_F(MasksTest, BothLayoutsRoundTrip) {
  const MaskImage m = sample();
  for (const MaskFormat format : {MaskFormat::png, MaskFormat::json}) {
    const fs::path sub = dir_ / std::string(name(format));
    fs::create_directories(sub);
    write_masks(sub, "000001", m, format);
    const MaskImage back = read_masks(sub, "000001", 7, 4);
    EXPECT_EQ(back.mask, m.mask) << name(format);
    EXPECT_EQ(back.cls, m.cls) << name(format);
  }
  EXPECT_EQ(png_size(dir_ / "png" / "000001_instance.png"), std::make_pair(7, 4));
}

TEST_F(MasksTest, WrongSizeIsRefused) {
  write_masks(dir_, "000001", sample(), MaskFormat::png);
  const std::string e = error_of([&] { (void)read_masks(dir_, "000001", 1242, 375); });
  EXPECT_NE(e.find("7 x 4 pixels, the frame's image is 1242 x 375"), std::string::npos) << e;
}

TEST_F(MasksTest, UnknownClassIsRefused) {
  MaskImage m = sample();
  write_masks(dir_, "000001", m, MaskFormat::png);
  m.cls[0] = 9;
  const auto bytes = encode_png8(m.width, m.height, m.cls);
  std::ofstream(dir_ / "000001_class.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  std::string e = error_of([&] { (void)read_masks(dir_, "000001", 7, 4); });
  EXPECT_NE(e.find("unknown class code 9 at pixel (0, 0)"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { write_masks(dir_, "000002", m, MaskFormat::png); }).find("unknown"),
            std::string::npos);

  std::ofstream(dir_ / "000003.json")
      << R"({"format":"mixsup-masks","version":1,"width":7,"height":4,)"
      << R"("masks":[{"id":1,"class":"Bus","counts":[3,2]}]})";
  e = error_of([&] { (void)read_masks(dir_, "000003", 7, 4); });
  EXPECT_NE(e.find("\"Bus\" is not a thing class"), std::string::npos) << e;
}

TEST_F(MasksTest, TruncatedPngIsRefused) {
  write_masks(dir_, "000001", sample(), MaskFormat::png);
  const fs::path file = dir_ / "000001_instance.png";
  fs::resize_file(file, fs::file_size(file) - 20);
  const std::string e = error_of([&] { (void)read_masks(dir_, "000001", 7, 4); });
  EXPECT_NE(e.find("000001_instance.png: truncated PNG"), std::string::npos) << e;
}

TEST_F(MasksTest, OtherBadFilesAreRefusedClearly) {
  EXPECT_NE(error_of([&] { (void)read_masks(dir_, "000009", 7, 4); }).find("no masks for frame"),
            std::string::npos);
  // An 8-bit instance PNG (e.g. a colour-mapped picture saved by mistake).
  const MaskImage m = sample();
  write_masks(dir_, "000001", m, MaskFormat::png);
  fs::copy_file(dir_ / "000001_class.png", dir_ / "000001_instance.png",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(error_of([&] { (void)read_masks(dir_, "000001", 7, 4); }).find("must be a 16-bit PNG"),
            std::string::npos);
  std::ofstream(dir_ / "000004.json")
      << R"({"format":"mixsup-masks","version":1,"width":7,"height":4,)"
      << R"("masks":[{"id":1,"class":"Car","counts":[20,20]}]})";
  EXPECT_NE(error_of([&] { (void)read_masks(dir_, "000004", 7, 4); }).find("run past"),
            std::string::npos);
}

TEST_F(MasksTest, PngBytesAreDeterministic) {
  const MaskImage m = sample();
  EXPECT_EQ(encode_png16(m.width, m.height, m.mask), encode_png16(m.width, m.height, m.mask));
}

}  // namespace
}  // namespace mixsup::autolabel
