#include "mixsup/autolabel/sar.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace mixsup::autolabel {
namespace {

const std::uint8_t kCar = mask_class_code(io::ObjectType::car);
const std::uint8_t kVan = mask_class_code(io::ObjectType::van);
const std::uint8_t kPed = mask_class_code(io::ObjectType::pedestrian);

// A blob of n points 0.1 m apart along y at (x, y0).
void blob(std::vector<geometry::Point>& pts, PointMasks& m, float x, float y0, int n,
          std::uint16_t mask, std::uint8_t cls) {
  for (int i = 0; i < n; ++i) {
    pts.push_back({x, y0 + 0.1F * static_cast<float>(i), 0.0F, 0.0F});
    m.mask.push_back(mask);
    m.cls.push_back(cls);
    m.in_image.push_back(1);
  }
}

TEST(SarTest, SplitKeepsEachMaskInItsLargestComponentAndDropsTheRest) {
  std::vector<geometry::Point> pts;
  PointMasks m;
  blob(pts, m, 10.0F, 0.0F, 6, 1, kCar);  // the car
  blob(pts, m, 20.0F, 0.0F, 3, 1, kCar);  // mask 1 bleeding onto something 10 m behind
  const Segments s = refine(pts, m);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(s.instance[static_cast<std::size_t>(i)], 1);
  }
  for (int i = 6; i < 9; ++i) {  // a component whose only id after the split is "none"
    EXPECT_EQ(s.instance[static_cast<std::size_t>(i)], -1);
    EXPECT_EQ(s.cls[static_cast<std::size_t>(i)], 0);
  }
}

TEST(SarTest, MergeGivesAComponentItsMostFrequentMask) {
  std::vector<geometry::Point> pts;
  PointMasks m;
  blob(pts, m, 10.0F, 0.0F, 5, 2, kCar);  // over-segmented: two masks, one object
  blob(pts, m, 10.0F, 0.5F, 3, 9, kCar);
  const Segments s = refine(pts, m);
  for (const std::int32_t id : s.instance) {
    EXPECT_EQ(id, 2);
  }
  // Without SAR the two masks stay two segments.
  EXPECT_EQ(segments_of(m).instance[6], 9);
}

TEST(SarTest, AComponentMostlyWithoutMaskIsDroppedAsAFalsePositive) {
  std::vector<geometry::Point> pts;
  PointMasks m;
  blob(pts, m, 10.0F, 0.0F, 5, 0, kPed);  // class but no mask
  blob(pts, m, 10.0F, 0.5F, 2, 4, kPed);  // a small mask on the same component
  blob(pts, m, 10.0F, 5.0F, 4, 4, kPed);  // mask 4's larger part, elsewhere
  const Segments s = refine(pts, m);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(s.instance[static_cast<std::size_t>(i)], -1) << i;
  }
  for (int i = 7; i < 11; ++i) {
    EXPECT_EQ(s.instance[static_cast<std::size_t>(i)], 4) << i;
  }
}

TEST(SarTest, ClassesDoNotLinkButVehicleKindsDo) {
  std::vector<geometry::Point> pts;
  PointMasks m;
  blob(pts, m, 10.0F, 0.0F, 5, 1, kCar);
  blob(pts, m, 10.0F, 0.5F, 3, 2, kPed);  // 0.1 m from the car, another class
  std::vector<std::int32_t> comp;
  SarScratch scratch;
  comp = connected_components(pts, m.cls, {}, scratch);
  EXPECT_NE(comp[0], comp[5]);
  const Segments s = refine(pts, m);
  EXPECT_EQ(s.instance[0], 1);
  EXPECT_EQ(s.instance[5], 2);
  EXPECT_EQ(s.cls[5], kPed);
  // A van touching the car is one component: the car's mask wins it.
  for (std::size_t i = 5; i < 8; ++i) {
    m.cls[i] = kVan;
  }
  comp = connected_components(pts, m.cls, {}, scratch);
  EXPECT_EQ(comp[0], comp[5]);
  EXPECT_EQ(refine(pts, m).instance[5], 1);
}

TEST(SarTest, TheLinkDistanceGrowsWithRange) {
  // Two points 1.5 m apart: beyond tau (1.0 m) near the sensor, within 0.04 * range at 50 m.
  const auto linked = [](float x, float gap, std::uint8_t cls) {
    const std::vector<geometry::Point> pts{{x, 0.0F, 0.0F, 0.0F}, {x, gap, 0.0F, 0.0F}};
    const std::vector<std::uint8_t> c{cls, cls};
    SarScratch scratch;
    const auto comp = connected_components(pts, c, {}, scratch);
    return comp[0] == comp[1];
  };
  EXPECT_FALSE(linked(10.0F, 1.5F, kCar));
  EXPECT_TRUE(linked(50.0F, 1.5F, kCar));   // 0.04 * 50 = 2 m
  EXPECT_TRUE(linked(10.0F, 0.9F, kCar));   // tau of vehicles
  EXPECT_FALSE(linked(10.0F, 0.9F, kPed));  // tau of the others: 0.65 m
  EXPECT_TRUE(linked(10.0F, 0.6F, kPed));
  EXPECT_FALSE(linked(100.0F, 4.5F, kCar));  // 0.04 * 100 = 4 m
  EXPECT_TRUE(linked(100.0F, 3.9F, kCar));
}

TEST(SarTest, ComponentsAgreeWithABruteForceSearch) {
  std::vector<geometry::Point> pts;
  std::vector<std::uint8_t> cls;
  std::uint64_t state = 12345;
  const auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(state >> 40) / static_cast<float>(1 << 24);
  };
  for (int i = 0; i < 400; ++i) {
    pts.push_back({5.0F + 70.0F * next(), -20.0F + 40.0F * next(), -1.0F + 2.0F * next(), 0.0F});
    cls.push_back(next() < 0.5F ? kCar : kPed);
  }
  SarScratch scratch;
  const SarConfig config;
  const auto comp = connected_components(pts, cls, config, scratch);
  std::vector<std::int32_t> parent(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    parent[i] = static_cast<std::int32_t>(i);
  }
  const auto find = [&](std::int32_t a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  const auto range = [](const geometry::Point& p) {
    return std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = i + 1; j < pts.size(); ++j) {
      if (cls[i] != cls[j]) {
        continue;
      }
      const float tau = cls[i] == kCar ? 1.0F : 0.65F;
      const float r = std::max(0.04F * std::max(range(pts[i]), range(pts[j])), tau);
      const float dx = pts[i].x - pts[j].x;
      const float dy = pts[i].y - pts[j].y;
      const float dz = pts[i].z - pts[j].z;
      if (dx * dx + dy * dy + dz * dz < r * r) {
        const std::int32_t a = find(static_cast<std::int32_t>(i));
        const std::int32_t b = find(static_cast<std::int32_t>(j));
        parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(comp[i], find(static_cast<std::int32_t>(i))) << i;
  }
}

}  // namespace
}  // namespace mixsup::autolabel
