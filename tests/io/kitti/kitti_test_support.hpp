#pragma once
// Shared pieces of the KITTI tests: the real frames' folder, fresh scratch folders, seeded
// random numbers and a hand-made calibration whose numbers are easy to check by hand.

#include <atomic>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <system_error>
#include <unistd.h>

#include <gtest/gtest.h>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::kitti::testing {

// The six real frames (read-only). Tests that need them fail, not skip, when they are missing.
inline std::filesystem::path real_data_dir() {
  return MIXSUP_KITTI_DATA_DIR;
}

inline ::testing::AssertionResult real_data_present() {
  const std::filesystem::path dir = real_data_dir();
  std::error_code ec;
  if (std::filesystem::is_directory(dir / "velodyne", ec)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "the real KITTI frames are missing: expected " << dir.string()
         << "/{velodyne,label_2,calib} (the shared data folder next to the repository)";
}

// A folder of its own for each test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "mixsup_kitti_" + std::to_string(::getpid()) + "_" +
                       std::to_string(counter++) + "_" +
                       (info != nullptr ? std::string(info->name()) : std::string("x"));
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Seeded uniform numbers with our own mapping, identical on every platform.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(gen_() >> 8U) * 0x1.0p-24;  // [0, 1)
    return lo + (hi - lo) * u;
  }
  float uniform_f(double lo, double hi) { return static_cast<float>(uniform(lo, hi)); }
  std::uint32_t bits() { return static_cast<std::uint32_t>(gen_()); }

 private:
  std::mt19937 gen_;
};

// Camera axes from LiDAR axes without any rotation or offset: rect = (-y, -z, x); a pinhole
// with focal length 700 px and principal point (600, 180).
inline io::Calib simple_calib() {
  io::Calib c;
  c.tr_velo_to_cam << 0, -1, 0, 0,  //
      0, 0, -1, 0,                  //
      1, 0, 0, 0;
  c.r0_rect.setIdentity();
  c.p2 << 700, 0, 600, 0,  //
      0, 700, 180, 0,      //
      0, 0, 1, 0;
  return c;
}

inline bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

inline ::testing::AssertionResult boxes_identical(const geometry::Box& a, const geometry::Box& b) {
  const float fa[] = {a.x, a.y, a.z, a.l, a.w, a.h, a.yaw};
  const float fb[] = {b.x, b.y, b.z, b.l, b.w, b.h, b.yaw};
  for (int i = 0; i < 7; ++i) {
    if (!same_bits(fa[i], fb[i])) {
      return ::testing::AssertionFailure()
             << "field " << i << ": " << fa[i] << " vs " << fb[i] << " (bits differ)";
    }
  }
  return ::testing::AssertionSuccess();
}

// Every field that label_2 carries, compared bit for bit.
inline ::testing::AssertionResult objects_identical(const io::Object& a, const io::Object& b,
                                                    bool compare_score) {
  if (a.type != b.type) {
    return ::testing::AssertionFailure()
           << "type " << io::kitti_name(a.type) << " vs " << io::kitti_name(b.type);
  }
  if (auto r = boxes_identical(a.box, b.box); !r) {
    return r;
  }
  if (!same_bits(a.truncation, b.truncation) || a.occlusion != b.occlusion ||
      !same_bits(a.alpha, b.alpha)) {
    return ::testing::AssertionFailure() << "truncation, occlusion or alpha differ";
  }
  for (std::size_t k = 0; k < 4; ++k) {
    if (!same_bits(a.bbox2d[k], b.bbox2d[k])) {
      return ::testing::AssertionFailure()
             << "bbox2d[" << k << "] " << a.bbox2d[k] << " vs " << b.bbox2d[k];
    }
  }
  if (compare_score && !same_bits(a.score, b.score)) {
    return ::testing::AssertionFailure() << "score " << a.score << " vs " << b.score;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace mixsup::kitti::testing
