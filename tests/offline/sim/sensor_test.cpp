#include "mixsup/sim/sensor.hpp"

#include <cmath>
#include <cstring>
#include <numbers>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

namespace mixsup::sim {
namespace {

using Eigen::Vector3d;

Eigen::Isometry3d pose_at(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Vector3d(x, y, z);
  return p;
}

SensorConfig exact_sensor(std::vector<float> elevations, int columns) {
  SensorConfig s;
  s.elevation_deg = std::move(elevations);
  s.columns = columns;
  s.range_noise = 0.0F;
  s.dropout = 0.0F;
  return s;
}

Scene empty_scene() {
  Scene scene;
  scene.ground.enabled = false;
  return scene;
}

TEST(SensorTest, SingleBeamSeesAWallTenMetresAhead) {
  Scene scene = empty_scene();
  // World z = 0 is the ground; the sensor sits 1.73 m up, so centre the wall there.
  scene.primitives.push_back(
      make_box(pose_at(10.2, 0.0, 1.73), {0.4, 2.0, 3.0}, {0.5F, 0.0F}, io::PointClass::building));
  scene.primitives.push_back(
      make_box(pose_at(0.0, 7.1, 1.73), {2.0, 0.2, 3.0}, {0.5F, 0.0F}, io::PointClass::fence));
  const io::Frame f = render_frame(scene, exact_sensor({0.0F}, 4), 1, "wall");
  ASSERT_EQ(f.points.size(), 2U);  // columns at 0, 90, 180 and 270 degrees: two see a wall
  ASSERT_TRUE(f.has_point_labels());
  EXPECT_NEAR(f.points[0].x, 10.0F, 1e-5F);
  EXPECT_NEAR(f.points[0].y, 0.0F, 1e-5F);
  EXPECT_NEAR(f.points[0].z, 0.0F, 1e-5F);
  EXPECT_EQ(f.point_class[0], io::PointClass::building);
  EXPECT_NEAR(f.points[1].y, 7.0F, 1e-5F);
  EXPECT_NEAR(f.points[1].x, 0.0F, 1e-5F);
  EXPECT_EQ(f.point_class[1], io::PointClass::fence);
  EXPECT_EQ(f.instance[0], -1);
  // Normal incidence: the intensity is the reflectivity.
  EXPECT_NEAR(f.points[0].intensity, 0.5F, 1e-5F);
}

TEST(SensorTest, IntensityFollowsIncidence) {
  Scene scene = empty_scene();
  // A wall turned by 60 degrees: the ray along +x meets it at 60 degrees incidence.
  scene.primitives.push_back(make_box(pose_at(10.0, 0.0, 1.73, std::numbers::pi / 3.0),
                                      {0.2, 6.0, 3.0}, {0.8F, 0.0F}, io::PointClass::building));
  const io::Frame f = render_frame(scene, exact_sensor({0.0F}, 4), 1, "tilted");
  ASSERT_EQ(f.points.size(), 1U);
  EXPECT_NEAR(f.points[0].intensity, 0.8F * 0.5F, 1e-4F);
  // The face nearest the sensor is 0.1 m before the centre along the wall normal.
  EXPECT_NEAR(f.points[0].x, 10.0F - 0.1F / std::cos(static_cast<float>(std::numbers::pi / 3.0)),
              1e-4F);
}

TEST(SensorTest, GroundPointsLieOnTheTiltedPlane) {
  Scene scene;
  scene.ground.slope_x = 0.01F;
  scene.ground.slope_y = -0.015F;
  scene.ground.curb_height = 0.0F;  // no roads: everything is terrain at curb height
  scene.ground.terrain.dropout = 0.0F;
  const SensorConfig s = exact_sensor({-5.0F, -10.0F, -20.0F}, 360);
  const io::Frame f = render_frame(scene, s, 1, "ground");
  ASSERT_EQ(f.points.size(), 3U * 360U);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const auto& p = f.points[i];
    ASSERT_NEAR(p.z, -s.mount_height + 0.01F * p.x - 0.015F * p.y, 1e-4F) << i;
    ASSERT_EQ(f.point_class[i], io::PointClass::ground);
  }
  // On flat ground a beam at -10 degrees lands at 1.73 / tan(10 degrees).
  scene.ground.slope_x = scene.ground.slope_y = 0.0F;
  const io::Frame flat = render_frame(scene, exact_sensor({-10.0F}, 8), 1, "flat");
  ASSERT_EQ(flat.points.size(), 8U);
  EXPECT_NEAR(std::hypot(flat.points[0].x, flat.points[0].y),
              1.73F / std::tan(10.0F * std::numbers::pi_v<float> / 180.0F), 1e-3F);
}

TEST(SensorTest, CurbFaceAndSidewalkAreRaised) {
  Scene scene;
  scene.ground.curb_height = 0.15F;
  scene.ground.roads.push_back({true, 0.0F, 4.0F, 3.0F});  // road |y| <= 4, sidewalk to 7
  // Looking left (+y) the beams cross the kerb line y = 4: steep beams land on the road,
  // shallow ones on the sidewalk top, one in between on the kerb face.
  std::vector<float> elev;
  for (float e = -25.0F; e <= -13.0F; e += 0.25F) {
    elev.push_back(e);
  }
  const io::Frame f = render_frame(scene, exact_sensor(elev, 4), 1, "curb");
  int road = 0;
  int side = 0;
  int face = 0;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const auto& p = f.points[i];
    if (std::abs(p.x) > 1e-3F || p.y < 0.0F) {
      continue;  // only the +y column
    }
    if (f.point_class[i] == io::PointClass::road) {
      ++road;
      EXPECT_LE(p.y, 4.0F + 1e-4F);
      EXPECT_NEAR(p.z, -1.73F, 1e-4F);
    } else {
      ASSERT_EQ(f.point_class[i], io::PointClass::sidewalk);
      if (std::abs(p.y - 4.0F) < 1e-3F) {
        ++face;
        EXPECT_GT(p.z, -1.73F);
        EXPECT_LT(p.z, -1.58F);
      } else {
        ++side;
        EXPECT_NEAR(p.z, -1.58F, 1e-4F);
      }
    }
  }
  EXPECT_GT(road, 5);
  EXPECT_GT(side, 5);
  EXPECT_GE(face, 1);
}

TEST(SensorTest, NoiseAndDropoutHaveTheirStatistics) {
  Scene scene = empty_scene();
  // The sensor inside a closed room: every ray meets a wall from inside.
  scene.primitives.push_back(make_box(pose_at(0.0, 0.0, 1.73), {20.0, 20.0, 40.0}, {0.5F, 0.0F},
                                      io::PointClass::building));
  SensorConfig s = exact_sensor({0.0F}, 20000);
  s.range_noise = 0.05F;
  s.dropout = 0.1F;
  const io::Frame f = render_frame(scene, s, 3, "room");
  const double kept = static_cast<double>(f.points.size()) / 20000.0;
  EXPECT_NEAR(kept, 0.9, 0.01);
  double sum = 0.0;
  double sq = 0.0;
  for (const auto& p : f.points) {
    const double a = std::atan2(p.y, p.x);
    // Exact range to the square room's wall along this azimuth.
    const double exact = 10.0 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
    const double e = std::hypot(p.x, p.y) - exact;
    sum += e;
    sq += e * e;
  }
  const double n = static_cast<double>(f.points.size());
  EXPECT_NEAR(sum / n, 0.0, 0.003);
  EXPECT_NEAR(std::sqrt(sq / n), 0.05, 0.003);
  // Another seed, other noise.
  const io::Frame g = render_frame(scene, s, 4, "room");
  EXPECT_FALSE(
      g.points.size() == f.points.size() &&
      std::memcmp(g.points.data(), f.points.data(), f.points.size() * sizeof(f.points[0])) == 0);
}

TEST(SensorTest, DifficultyFollowsVisibilityAndRange) {
  Scene scene;
  scene.ground.curb_height = 0.0F;
  const Material paint{0.5F, 0.0F};
  // Two boxes of car size: one in the open at 15 m, one at 20 m whose lower 80 % hides
  // behind a wall, one at 45 m in the open, and one hidden completely.
  const auto car = [&](double x, double y) {
    const Primitive body =
        make_box(pose_at(x, y, 0.75), {3.9, 1.6, 1.5}, paint, io::PointClass::car);
    add_object(scene, io::ObjectType::car, std::span(&body, 1), 0.0);
  };
  car(15.0, 0.0);
  car(20.0, 10.0);
  car(45.0, -8.0);
  car(-20.0, 0.0);
  scene.primitives.push_back(
      make_box(pose_at(16.0, 8.0, 0.675), {0.3, 6.0, 1.35}, paint, io::PointClass::building));
  scene.primitives.push_back(
      make_box(pose_at(-15.0, 0.0, 2.0), {0.3, 6.0, 4.0}, paint, io::PointClass::building));
  SensorConfig s;
  s.range_noise = 0.0F;
  s.dropout = 0.0F;
  const io::Frame f = render_frame(scene, s, 1, "occl");
  ASSERT_EQ(f.objects.size(), 4U);
  EXPECT_EQ(f.objects[0].occlusion, 0);
  EXPECT_EQ(f.objects[0].difficulty, io::Difficulty::easy);
  EXPECT_EQ(f.objects[1].occlusion, 2);
  EXPECT_EQ(f.objects[1].difficulty, io::Difficulty::hard);
  EXPECT_EQ(f.objects[2].occlusion, 0);
  EXPECT_EQ(f.objects[2].difficulty, io::Difficulty::moderate);
  EXPECT_EQ(f.objects[3].num_points, 0);
  EXPECT_EQ(f.objects[3].difficulty, io::Difficulty::unknown);
  EXPECT_GT(f.objects[0].num_points, f.objects[1].num_points);
  EXPECT_EQ(io::synthetic_difficulty(10.0F, 0, 4), io::Difficulty::unknown);
  EXPECT_EQ(io::synthetic_difficulty(60.0F, 0, 100), io::Difficulty::hard);
  EXPECT_EQ(occlusion_level(0.5F), 1);
}

// The binned, early-stopping caster against brute force over every primitive: same returns,
// same ranges, same surfaces, on a real default scene.
TEST(SensorTest, AcceleratedCastingMatchesBruteForce) {
  Scene scene = make_scene(preset("default"), 21);
  for (Primitive& p : scene.primitives) {
    p.material.dropout = 0.0F;
  }
  for (Material* m :
       {&scene.ground.road, &scene.ground.marking, &scene.ground.sidewalk, &scene.ground.terrain}) {
    m->dropout = 0.0F;
  }
  SensorConfig s = exact_sensor({2.0F, 0.5F, -0.7F, -2.0F, -5.0F, -9.0F, -15.0F, -24.9F}, 500);
  const io::Frame f = render_frame(scene, s, 1, "brute");
  const Eigen::Vector3f origin(0.0F, 0.0F, s.mount_height);
  std::size_t k = 0;
  int other_surface = 0;
  for (int j = 0; j < s.columns; ++j) {
    const double a = 2.0 * std::numbers::pi * j / s.columns;
    for (const float e_deg : s.elevation_deg) {
      const double e = static_cast<double>(e_deg) * std::numbers::pi / 180.0;
      const auto ce = static_cast<float>(std::cos(e));
      const Eigen::Vector3f d(ce * static_cast<float>(std::cos(a)),
                              ce * static_cast<float>(std::sin(a)),
                              static_cast<float>(std::sin(e)));
      float t = std::min(intersect_ground(scene.ground, origin, d, s.max_range).t, s.max_range);
      std::int32_t instance = -1;
      io::PointClass cls = io::PointClass::unknown;
      for (const Primitive& p : scene.primitives) {
        const float th = intersect(p, origin, d, 1e-4F, t);
        if (th < t) {
          t = th;
          instance = p.instance;
          cls = p.point_class;
        }
      }
      if (!(t < s.max_range) || t < s.min_range) {
        continue;
      }
      ASSERT_LT(k, f.points.size()) << "column " << j;
      const auto& q = f.points[k];
      ASSERT_NEAR(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), t, 1e-3F)
          << "column " << j << " elevation " << e_deg;
      ASSERT_EQ(f.instance[k], instance) << "column " << j << " elevation " << e_deg;
      if (cls != io::PointClass::unknown && f.point_class[k] != cls) {
        ++other_surface;  // a tie between touching primitives
      }
      ++k;
    }
  }
  EXPECT_EQ(k, f.points.size());
  EXPECT_LE(other_surface, 2);
  EXPECT_GT(k, 2000U);
}

TEST(SensorTest, BadConfigurationsAreRejected) {
  SensorConfig s;
  s.columns = 0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = SensorConfig{};
  s.elevation_deg.clear();
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = SensorConfig{};
  s.max_range = 0.5F;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = SensorConfig{};
  s.dropout = 1.5F;
  try {
    validate(s);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dropout"), std::string::npos);
  }
  EXPECT_NO_THROW(validate(SensorConfig{}));
  const std::vector<float> e = hdl64e_elevations_deg();
  ASSERT_EQ(e.size(), 64U);
  EXPECT_FLOAT_EQ(e.front(), 2.0F);
  EXPECT_NEAR(e.back(), -24.9F, 1e-5F);
}

TEST(SensorTest, CalibIsKittiFrameZero) {
  const io::Calib c = synthetic_calib();
  EXPECT_DOUBLE_EQ(c.p2(0, 0), 707.0493);
  EXPECT_DOUBLE_EQ(c.p2(1, 3), -0.3454157);
  EXPECT_DOUBLE_EQ(c.tr_velo_to_cam(2, 3), -0.3321029);
  EXPECT_DOUBLE_EQ(c.r0_rect(0, 1), 0.01009263);
}

// Flat ground only: every return lies on the road plane, on one of the preset's beams, and every
// beam that can reach the ground within range does.
TEST(SensorPresets, BeamTablesAndMountHeightPutPointsWhereGeometrySays) {
  for (const std::string& name : sensor_preset_names()) {
    for (const float mount : {1.73F, 1.40F, 2.10F}) {
      SensorConfig s = sensor_preset(name);
      s.mount_height = mount;
      s.range_noise = 0.0F;
      s.dropout = 0.0F;
      s.columns = 360;
      Scene scene;  // the ground, flat (no curb), nothing on it
      scene.ground.curb_height = 0.0F;
      const io::Frame f = render_frame(scene, s, 1, "000000");
      ASSERT_FALSE(f.points.empty()) << name;
      std::vector<int> hits(s.elevation_deg.size(), 0);
      for (const geometry::Point& p : f.points) {
        ASSERT_NEAR(p.z, -mount, 1e-3) << name << " at " << mount;
        const double e = std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / std::numbers::pi;
        std::size_t best = 0;
        for (std::size_t b = 1; b < s.elevation_deg.size(); ++b) {
          if (std::fabs(e - s.elevation_deg[b]) < std::fabs(e - s.elevation_deg[best])) {
            best = b;
          }
        }
        ASSERT_NEAR(e, s.elevation_deg[best], 1e-3) << name;
        ++hits[best];
      }
      for (std::size_t b = 0; b < s.elevation_deg.size(); ++b) {
        const double down = -s.elevation_deg[b] * std::numbers::pi / 180.0;
        const double range = down > 0 ? mount / std::sin(down) : 1e9;
        const bool reachable = range >= s.min_range + 0.01 && range <= s.max_range - 0.01;
        // Terrain drops 5 % of its returns by itself (the material's own dropout).
        if (reachable) {
          EXPECT_GT(hits[b], s.columns * 85 / 100)
              << name << " beam " << b << " at " << s.elevation_deg[b] << " deg, range " << range;
        } else {
          EXPECT_EQ(hits[b], 0) << name << " beam " << b << " at " << s.elevation_deg[b];
        }
      }
    }
  }
}

TEST(SensorPresets, TablesFollowTheDataSheets) {
  const auto check = [](const std::string& name, std::size_t beams, float top, float bottom) {
    const SensorConfig s = sensor_preset(name);
    ASSERT_EQ(s.elevation_deg.size(), beams) << name;
    EXPECT_NEAR(s.elevation_deg.front(), top, 1e-4) << name;
    EXPECT_NEAR(s.elevation_deg.back(), bottom, 1e-4) << name;
    EXPECT_NO_THROW(validate(s));
  };
  check("hdl64e", 64, 2.0F, -24.9F);
  check("hdl32e", 32, 10.67F, -30.67F);
  check("vlp16", 16, 15.0F, -15.0F);
  check("os1-128", 128, 22.5F, -22.5F);
  EXPECT_NEAR(sensor_preset("hdl32e").elevation_deg[1] - sensor_preset("hdl32e").elevation_deg[0],
              -4.0F / 3.0F, 1e-3);
  EXPECT_EQ(sensor_preset("hdl64e").elevation_deg, SensorConfig{}.elevation_deg);
  try {
    (void)sensor_preset("hdl-65");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vlp16"), std::string::npos) << e.what();
  }
}

TEST(SensorPresets, SameSeedSameFrameAndMoreBeamsMorePoints) {
  const ScenePreset p = preset("default");
  const io::Frame a = simulate_frame(p, sensor_preset("vlp16"), 5, "000005");
  const io::Frame b = simulate_frame(p, sensor_preset("vlp16"), 5, "000005");
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof a.points[0]), 0);
  const io::Frame dense = simulate_frame(p, sensor_preset("os1-128"), 5, "000005");
  EXPECT_GT(dense.points.size(), 4 * a.points.size());
}

// The randomized sensor: drawn from the seed alone, from the three bases but never vlp16, with
// its draws in range; on flat ground its returns lie on the level frame's road plane (-1.73 m)
// whatever the mount, and its steepest live beam lands where the drawn mount puts it.
TEST(RandomizedSensor, DrawsFromTheSeedAndKeepsTheLevelFrame) {
  std::set<std::size_t> bases;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const SensorConfig s = randomized_sensor(seed);
    const SensorConfig again = randomized_sensor(seed);
    EXPECT_EQ(s.elevation_deg, again.elevation_deg);
    EXPECT_EQ(s.mount_height, again.mount_height);
    EXPECT_EQ(s.range_noise, again.range_noise);
    EXPECT_NO_THROW(validate(s));
    EXPECT_GE(s.mount_height, 1.4F);
    EXPECT_LE(s.mount_height, 2.1F);
    EXPECT_EQ(s.frame_height, 1.73F);
    EXPECT_GE(s.range_noise, 0.01F);
    EXPECT_LE(s.range_noise, 0.04F);
    std::size_t base = 0;
    for (const std::size_t n : {std::size_t{32}, std::size_t{64}, std::size_t{128}}) {
      base = s.elevation_deg.size() <= n && s.elevation_deg.size() > n * 3 / 4 ? n : base;
    }
    ASSERT_NE(base, 0U) << s.elevation_deg.size() << " beams";
    bases.insert(base);
  }
  EXPECT_EQ(bases.size(), 3U);
  EXPECT_NE(randomized_sensor(1).mount_height, randomized_sensor(2).mount_height);

  for (const std::uint64_t seed : {3ULL, 4ULL, 5ULL}) {
    SensorConfig s = randomized_sensor(seed);
    s.range_noise = 0.0F;
    s.columns = 360;
    Scene scene;
    scene.ground.curb_height = 0.0F;
    const io::Frame f = render_frame(scene, s, 1, "000000");
    ASSERT_FALSE(f.points.empty());
    double nearest = 1e9;
    for (const geometry::Point& p : f.points) {
      ASSERT_NEAR(p.z, -1.73F, 1e-3) << "mount " << s.mount_height;
      nearest = std::min(nearest, std::hypot(static_cast<double>(p.x), static_cast<double>(p.y)));
    }
    const double steepest = -s.elevation_deg.back() * std::numbers::pi / 180.0;
    EXPECT_NEAR(nearest, s.mount_height / std::tan(steepest), 0.02) << "mount " << s.mount_height;
  }
}

}  // namespace
}  // namespace mixsup::sim
