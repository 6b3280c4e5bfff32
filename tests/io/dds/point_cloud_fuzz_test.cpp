// Seeded random damage to a valid cloud's self-description: parse_layout must either accept
// it or name a fault, and read_points on an accepted cloud must stay inside the data (the data
// buffer is exactly its declared length, so AddressSanitizer catches a single byte over).

#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"

#include "cloud_builder.hpp"

namespace mixsup::dds {
namespace {

// Own mapping, not std::uniform_int_distribution: identical on every platform.
std::uint32_t below(std::mt19937_64& rng, std::uint64_t n) {
  return static_cast<std::uint32_t>(rng() % n);
}

std::uint32_t nasty_u32(std::mt19937_64& rng, std::uint32_t near) {
  switch (below(rng, 8)) {
    case 0:
      return 0;
    case 1:
      return 1;
    case 2:
      return 0x7FFFFFFFU + below(rng, 3);
    case 3:
      return 0xFFFFFFFFU - below(rng, 3);
    case 4:
      return near + below(rng, 9) - 4;
    case 5:
      return near * (1 + below(rng, 4));
    case 6:
      return 1U << below(rng, 32);
    default:
      return below(rng, 64);
  }
}

TEST(DdsCloudFuzz, RandomHeaderDamageNeverReadsPastTheData) {
  std::mt19937_64 rng(20261215);
  constexpr int kCases = 2000;
  int accepted = 0;
  std::vector<int> faults(static_cast<std::size_t>(CloudFault::size_overflow) + 1, 0);
  std::vector<geometry::Point> out(64);
  for (int iter = 0; iter < kCases; ++iter) {
    Sample<PointCloud2Msg> sample;
    PointCloud2Msg& msg = sample.get();
    std::vector<geometry::Point> points(8 + below(rng, 24));
    for (auto& p : points) {
      p = {static_cast<float>(below(rng, 1000)) * 0.01F, 1.0F, 2.0F, 3.0F};
    }
    testing::make_standard_cloud(msg, points);
    const int n_mutations = 1 + static_cast<int>(below(rng, 3));
    for (int m = 0; m < n_mutations; ++m) {
      switch (below(rng, 9)) {
        case 0:
          msg.point_step = nasty_u32(rng, msg.point_step);
          break;
        case 1:
          msg.row_step = nasty_u32(rng, msg.row_step);
          break;
        case 2:
          msg.width = nasty_u32(rng, msg.width);
          break;
        case 3:
          msg.height = nasty_u32(rng, msg.height);
          break;
        case 4:
          msg.fields._buffer[below(rng, 4)].offset = nasty_u32(rng, 8);
          break;
        case 5:
          msg.fields._buffer[below(rng, 4)].datatype = static_cast<std::uint8_t>(below(rng, 11));
          break;
        case 6:
          msg.fields._buffer[below(rng, 4)].count = nasty_u32(rng, 1);
          break;
        case 7:
          testing::set_data_size(msg, below(rng, std::uint64_t{msg.data._length} * 2 + 2));
          break;
        default:
          msg.is_bigendian = !msg.is_bigendian;
          break;
      }
    }
    CloudLayout layout;
    const CloudFault fault = parse_layout(msg, 4096, layout);
    ++faults[static_cast<std::size_t>(fault)];
    if (fault != CloudFault::none) {
      continue;
    }
    ++accepted;
    ASSERT_LE(std::uint64_t{layout.row_step} * layout.height, msg.data._length);
    std::span<geometry::Point> dst(out.data(), below(rng, out.size() + 1));
    std::size_t non_finite = 0;
    const std::size_t finite = read_points(msg, layout, dst, non_finite);
    ASSERT_EQ(finite + non_finite, layout.points()) << "case " << iter;
  }
  // The damage must exercise both outcomes, or the test proves little.
  EXPECT_GT(accepted, 100);
  EXPECT_GT(kCases - accepted, 500);
  for (std::size_t i = 1; i < faults.size(); ++i) {
    if (static_cast<CloudFault>(i) == CloudFault::empty_fields ||
        static_cast<CloudFault>(i) == CloudFault::missing_xyz) {
      continue;  // names are not damaged here; ReportsEveryFault covers these
    }
    EXPECT_GT(faults[i], 0) << "fuzzing never produced " << to_string(static_cast<CloudFault>(i));
  }
}

}  // namespace
}  // namespace mixsup::dds
