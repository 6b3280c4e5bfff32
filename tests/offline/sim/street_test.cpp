// The street world of issue 21: cars with a front, and an appearance fitted to real frames.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/sim/intensity_census.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

namespace mixsup::sim {
namespace {

// The first hit of a ray on an object's primitives, in the object's own frame (u along the
// heading, v left, z up from the box's bottom); infinity when it misses.
struct ObjectView {
  std::span<const Primitive> parts;
  geometry::Box box;

  [[nodiscard]] Eigen::Vector3f world(float u, float v, float z) const {
    const float c = std::cos(box.yaw);
    const float s = std::sin(box.yaw);
    return {box.x + c * u - s * v, box.y + s * u + c * v, box.z - 0.5F * box.h + z};
  }
  [[nodiscard]] Eigen::Vector3f along(float du, float dz) const {
    return Eigen::Vector3f(std::cos(box.yaw) * du, std::sin(box.yaw) * du, dz).normalized();
  }
  [[nodiscard]] float first_hit(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
    float best = kNoHit;
    for (const Primitive& p : parts) {
      best = std::min(best, intersect(p, o, d));
    }
    return best;
  }
};

struct FrontCheck {
  int cars = 0;
  int bonnet_below_boot = 0;  // a vertical ray at 40 % ahead hits lower than at 40 % behind
  int glass_set_back = 0;     // a ray along the axis at roof height meets the cabin farther from
                              // the nose than from the tail
};

FrontCheck check_fronts(const ScenePreset& p) {
  FrontCheck c;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scene scene = make_scene(p, seed);
    for (const SceneObject& o : scene.objects) {
      if (o.type != io::ObjectType::car) {
        continue;
      }
      const ObjectView view{std::span<const Primitive>(scene.primitives).subspan(o.first, o.count),
                            o.box};
      ++c.cars;
      const float half = 0.5F * o.box.l;
      const Eigen::Vector3f down(0.0F, 0.0F, -1.0F);
      const float top = o.box.h + 1.0F;
      const float front_z = top - view.first_hit(view.world(0.8F * half, 0.0F, top), down);
      const float rear_z = top - view.first_hit(view.world(-0.8F * half, 0.0F, top), down);
      c.bonnet_below_boot += front_z < rear_z - 0.02F ? 1 : 0;
      const float z = 0.9F * o.box.h;
      const float from_nose =
          view.first_hit(view.world(half + 1.0F, 0.0F, z), view.along(-1.0F, 0.0F)) - 1.0F;
      const float from_tail =
          view.first_hit(view.world(-half - 1.0F, 0.0F, z), view.along(1.0F, 0.0F)) - 1.0F;
      c.glass_set_back += from_nose > from_tail + 0.3F ? 1 : 0;
    }
  }
  return c;
}

TEST(StreetWorldTest, CarsHaveAFrontWhereAskedAndOnlyThere) {
  const FrontCheck street = check_fronts(preset("street"));
  ASSERT_GT(street.cars, 30);
  EXPECT_EQ(street.bonnet_below_boot, street.cars);
  // Convertibles (a sixth of the cars with variety 0.4) may let the ray through to a seat.
  EXPECT_GE(street.glass_set_back, street.cars * 8 / 10) << street.cars;
  // The older worlds' cars are flat-topped at both ends: their bonnet is hardly ever lower.
  const FrontCheck plain = check_fronts(preset("default"));
  ASSERT_GT(plain.cars, 30);
  EXPECT_LE(plain.bonnet_below_boot, plain.cars / 20);
}

// The intensity of simulated street frames against the real KITTI frames, group by group, by
// the same census (offline/sim/README.md, "Appearance").
TEST(StreetWorldTest, IntensityMatchesTheRealFramesAndTheOldModelDoesNot) {
  const std::filesystem::path real_dir = MIXSUP_KITTI_DATA_DIR;
  if (!std::filesystem::exists(real_dir / "velodyne")) {
    GTEST_SKIP() << "no real KITTI frames at " << real_dir;
  }
  IntensityCensus real;
  for (const std::string& id : kitti::list_frames(real_dir)) {
    real.add(kitti::read_frame(real_dir, id));
  }
  IntensityCensus street;
  IntensityCensus lambertian;
  for (std::uint64_t seed = 11; seed <= 22; ++seed) {
    street.add(simulate_frame(preset("street"), SensorConfig{}, seed, std::to_string(seed)));
    lambertian.add(simulate_frame(preset("default"), SensorConfig{}, seed, std::to_string(seed)));
  }
  // The cyclist group of the real frames holds 18 points: too few to fit to.
  for (const IntensityGroup g :
       {IntensityGroup::road_near, IntensityGroup::road_far, IntensityGroup::car,
        IntensityGroup::pedestrian, IntensityGroup::other}) {
    const IntensitySummary r = real.summary(g);
    const IntensitySummary s = street.summary(g);
    const std::string name(intensity_group_name(g));
    ASSERT_GT(r.count, 400U) << name;
    ASSERT_GT(s.count, 200U) << name;
    EXPECT_NEAR(s.quantile[2], r.quantile[2], 0.05) << name << " median";
    EXPECT_NEAR(s.quantile[4], r.quantile[4], 0.08) << name << " p90";
    EXPECT_NEAR(s.zero_share, r.zero_share, 0.08) << name << " zeros";
    EXPECT_TRUE(r.hundredths) << name;
    EXPECT_TRUE(s.hundredths) << name;
  }
  // What issue 21 measured: the Lambertian road is far darker than KITTI's, with no zeros.
  const IntensitySummary old_road = lambertian.summary(IntensityGroup::road_near);
  EXPECT_GT(real.summary(IntensityGroup::road_near).quantile[2] - old_road.quantile[2], 0.15);
  EXPECT_EQ(old_road.zero_share, 0.0);
  EXPECT_FALSE(old_road.hundredths);
}

TEST(StreetWorldTest, SameSeedSameBytesAndTheOlderWorldsAreUnchanged) {
  const io::Frame a = simulate_frame(preset("street"), SensorConfig{}, 5, "5");
  const io::Frame b = simulate_frame(preset("street"), SensorConfig{}, 5, "5");
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(a.points[0])),
            0);
  // A default preset with the kitti appearance alone differs from default in intensity only.
  ScenePreset look = preset("default");
  look.appearance = Appearance::kitti;
  const io::Frame plain = simulate_frame(preset("default"), SensorConfig{}, 5, "5");
  const io::Frame kitti_look = simulate_frame(look, SensorConfig{}, 5, "5");
  ASSERT_EQ(plain.points.size(), kitti_look.points.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < plain.points.size(); ++i) {
    ASSERT_EQ(plain.points[i].x, kitti_look.points[i].x);
    ASSERT_EQ(plain.points[i].z, kitti_look.points[i].z);
    differ += plain.points[i].intensity != kitti_look.points[i].intensity ? 1 : 0;
  }
  EXPECT_GT(differ, plain.points.size() / 2);
}

}  // namespace
}  // namespace mixsup::sim
