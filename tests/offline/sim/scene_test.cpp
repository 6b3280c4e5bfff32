#include "mixsup/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/sim/sensor.hpp"

namespace mixsup::sim {
namespace {

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_frame(const io::Frame& a, const io::Frame& b) {
  if (!same_bytes(a.points, b.points) || !same_bytes(a.instance, b.instance) ||
      !same_bytes(a.point_class, b.point_class) || a.objects.size() != b.objects.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const io::Object& x = a.objects[i];
    const io::Object& y = b.objects[i];
    if (std::memcmp(&x.box, &y.box, sizeof(x.box)) != 0 || x.type != y.type ||
        x.instance_id != y.instance_id || x.num_points != y.num_points ||
        x.difficulty != y.difficulty || x.occlusion != y.occlusion) {
      return false;
    }
  }
  return true;
}

io::PointClass class_of(io::ObjectType t) {
  switch (t) {
    case io::ObjectType::car:
      return io::PointClass::car;
    case io::ObjectType::pedestrian:
      return io::PointClass::pedestrian;
    case io::ObjectType::cyclist:
      return io::PointClass::cyclist;
    default:
      return io::PointClass::unknown;
  }
}

// Three default frames shared by the tests (rendering is the slow part under sanitizers).
const std::vector<io::Frame>& default_frames() {
  static const std::vector<io::Frame> frames = [] {
    std::vector<io::Frame> f;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      f.push_back(simulate_frame(preset("default"), SensorConfig{}, seed, std::to_string(seed)));
    }
    return f;
  }();
  return frames;
}

TEST(PresetTest, NamesParseAndUnknownNamesAreListed) {
  ASSERT_GE(preset_names().size(), 3U);
  for (const std::string_view n : preset_names()) {
    const ScenePreset p = preset(n);
    EXPECT_EQ(p.name, n);
    EXPECT_GE(p.cars.min, 1);
    EXPECT_GE(p.pedestrians.min, 1);
    EXPECT_GE(p.cyclists.min, 1);
    EXPECT_LE(p.cars.min, p.cars.max);
  }
  EXPECT_GT(preset("dense").cars.min, preset("easy").cars.max);
  try {
    (void)preset("busy");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("busy"), std::string::npos);
    EXPECT_NE(what.find("default"), std::string::npos);
    EXPECT_NE(what.find("dense"), std::string::npos);
  }
}

struct SceneSums {
  double car_l = 0.0;
  double car_w = 0.0;
  double ped_h = 0.0;
  double cyc_l = 0.0;
  int cars = 0;
  int peds = 0;
  int cycs = 0;
  int children = 0;       // pedestrians below the adults' least height (1.45 m)
  int open_top_cars = 0;  // cars of 10 or more primitives (seats and heads instead of a roof)
  int loaded_cycles = 0;  // cyclists of 22 primitives (a box on the rack)
};

// Checks every object of the preset's scenes of seeds [first, last) and sums their sizes
// (void so that it may ASSERT).
void check_scenes(const ScenePreset& p, std::uint64_t first, std::uint64_t last, SceneSums& sum) {
  auto& [car_l, car_w, ped_h, cyc_l, cars, peds, cycs, children, open_top, loaded] = sum;
  for (std::uint64_t seed = first; seed < last; ++seed) {
    const Scene scene = make_scene(p, seed);
    const int total = static_cast<int>(scene.objects.size());
    EXPECT_GE(total, p.cars.min + p.pedestrians.min + p.cyclists.min) << seed;
    EXPECT_LE(total, p.cars.max + p.pedestrians.max + p.cyclists.max) << seed;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const SceneObject& o = scene.objects[i];
      ASSERT_EQ(o.instance_id, static_cast<int>(i));
      ASSERT_EQ(geometry::check_box(o.box), geometry::BoxError::none);
      // Its primitives carry its id and class, and its box is their tight box.
      for (std::uint32_t k = o.first; k < o.first + o.count; ++k) {
        ASSERT_EQ(scene.primitives[k].instance, o.instance_id);
        ASSERT_EQ(scene.primitives[k].point_class, class_of(o.type));
      }
      const geometry::Box tight =
          tight_box(std::span(scene.primitives).subspan(o.first, o.count), o.box.yaw);
      EXPECT_NEAR(tight.l, o.box.l, 1e-4F);
      EXPECT_NEAR(tight.h, o.box.h, 1e-4F);
      // The lowest part touches the ground under the centre (kerbs and slopes allow a little).
      const float ground = ground_height(scene.ground, o.box.x, o.box.y);
      EXPECT_NEAR(o.box.z - 0.5F * o.box.h, ground, 0.02F) << "object " << i << " seed " << seed;
      EXPECT_LE(std::hypot(o.box.x, o.box.y), p.object_range + 1e-3);
      for (std::size_t j = 0; j < i; ++j) {
        ASSERT_EQ(geometry::bev_intersection_area(o.box, scene.objects[j].box), 0.0)
            << "objects " << i << " and " << j << " overlap, seed " << seed;
      }
      switch (o.type) {
        case io::ObjectType::car:
          car_l += o.box.l;
          car_w += o.box.w;
          ++cars;
          open_top += o.count >= 10 ? 1 : 0;
          break;
        case io::ObjectType::pedestrian:
          ped_h += o.box.h;
          ++peds;
          children += o.box.h < 1.45F ? 1 : 0;
          break;
        case io::ObjectType::cyclist:
          cyc_l += o.box.l;
          ++cycs;
          loaded += o.count == 22 ? 1 : 0;
          break;
        default:
          ADD_FAILURE() << "unexpected type";
      }
    }
    // Every primitive not of an object is background.
    std::size_t object_prims = 0;
    for (const SceneObject& o : scene.objects) {
      object_prims += o.count;
    }
    EXPECT_EQ(std::count_if(scene.primitives.begin(), scene.primitives.end(),
                            [](const Primitive& q) { return q.instance >= 0; }),
              static_cast<std::ptrdiff_t>(object_prims));
  }
}

TEST(SceneTest, ObjectsStandOnTheGroundWithoutOverlapAndWithKittiSizes) {
  SceneSums s;
  ASSERT_NO_FATAL_FAILURE(check_scenes(preset("default"), 10, 16, s));
  ASSERT_GT(s.cars, 30);
  ASSERT_GT(s.peds, 8);
  ASSERT_GT(s.cycs, 4);
  EXPECT_NEAR(s.car_l / s.cars, 3.9, 0.25);
  EXPECT_NEAR(s.car_w / s.cars, 1.62, 0.1);
  EXPECT_NEAR(s.ped_h / s.peds, 1.73, 0.1);
  EXPECT_NEAR(s.cyc_l / s.cycs, 1.76, 0.15);
  // Without variety every object has its plain form.
  EXPECT_EQ(s.children, 0);
  EXPECT_EQ(s.open_top_cars, 0);
  EXPECT_EQ(s.loaded_cycles, 0);
}

TEST(SceneTest, VariedWorldHasRarerFormsWithTheSameRules) {
  const ScenePreset p = preset("varied");
  SceneSums s;
  ASSERT_NO_FATAL_FAILURE(check_scenes(p, 10, 22, s));
  ASSERT_GT(s.cars, 60);
  ASSERT_GT(s.peds, 30);
  ASSERT_GT(s.cycs, 10);
  // A third of the varied cars (variety 0.4, one style in three) have an open top.
  EXPECT_GT(s.open_top_cars, s.cars / 20) << s.open_top_cars << " of " << s.cars;
  EXPECT_GT(s.children, 0) << s.peds << " pedestrians";
  EXPECT_GT(s.loaded_cycles, 0) << s.cycs << " cyclists";
  EXPECT_NEAR(s.car_l / s.cars, 3.9, 0.25);
  EXPECT_NEAR(s.car_w / s.cars, 1.62, 0.1);
  EXPECT_NEAR(s.cyc_l / s.cycs, 1.76, 0.15);
  const Scene a = make_scene(p, 3);
  const Scene b = make_scene(p, 3);
  ASSERT_EQ(a.primitives.size(), b.primitives.size());
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.objects[i].box, &b.objects[i].box, sizeof(geometry::Box)), 0);
  }
}

// Car-sized clutter on the road (any background primitive over 2 m long): with no vans and no
// look-alikes beside cars it can only be a trailer or a skip.
int car_sized_clutter_on_roads(CountRange lookalikes) {
  ScenePreset p = preset("default");
  p.parked_vans = {0, 0};
  p.lookalike_probability = 0.0;
  p.car_lookalikes = lookalikes;
  int n = 0;
  for (std::uint64_t seed = 40; seed < 44; ++seed) {
    const Scene scene = make_scene(p, seed);
    for (const Primitive& q : scene.primitives) {
      const Eigen::Vector3f size = q.hi - q.lo;
      const float x = 0.5F * (q.lo.x() + q.hi.x());
      const float y = 0.5F * (q.lo.y() + q.hi.y());
      n += q.instance < 0 && q.point_class == io::PointClass::clutter &&
                   std::max(size.x(), size.y()) > 2.0F &&
                   surface_at(scene.ground, x, y) == Surface::road
               ? 1
               : 0;
    }
  }
  return n;
}

TEST(SceneTest, CarLookAlikesParkOnTheRoadsOnlyWhenAskedFor) {
  EXPECT_EQ(car_sized_clutter_on_roads({0, 0}), 0);
  // 3 per scene, 4 scenes; a few may find no free spot.
  EXPECT_GE(car_sized_clutter_on_roads({3, 3}), 8);
}

// Cyclists with and without their look-alikes (parked bicycles off the road beside them): with
// no other clutter and no pedestrians, clutter near a cyclist can only be its look-alike.
int cyclists_with_clutter_beside(double lookalike_probability, int& cyclists) {
  ScenePreset p = preset("default");
  p.pedestrians = {0, 0};
  p.parked_vans = {0, 0};
  p.clutter_per_100m = 0.0;
  p.cyclists = {3, 3};
  p.lookalike_probability = lookalike_probability;
  int with = 0;
  cyclists = 0;
  for (std::uint64_t seed = 30; seed < 40; ++seed) {
    const Scene scene = make_scene(p, seed);
    for (const SceneObject& o : scene.objects) {
      if (o.type != io::ObjectType::cyclist) {
        continue;
      }
      ++cyclists;
      const bool beside =
          std::any_of(scene.primitives.begin(), scene.primitives.end(), [&](const Primitive& q) {
            const float x = 0.5F * (q.lo.x() + q.hi.x());
            const float y = 0.5F * (q.lo.y() + q.hi.y());
            return q.instance < 0 && q.point_class == io::PointClass::clutter &&
                   std::hypot(x - o.box.x, y - o.box.y) < 4.0F && q.hi.z() - q.lo.z() < 1.3F;
          });
      with += beside ? 1 : 0;
    }
  }
  return with;
}

TEST(SceneTest, CyclistsGetParkedBicyclesAsLookAlikes) {
  int cyclists = 0;
  const int always = cyclists_with_clutter_beside(1.0, cyclists);
  ASSERT_GT(cyclists, 20);
  // Most cyclists ride near the kerb, so a look-alike often finds no free spot off the road in
  // its 8 tries (19 of 30 found one when this was written).
  EXPECT_GT(always, cyclists / 2) << always << " of " << cyclists;
  EXPECT_EQ(cyclists_with_clutter_beside(0.0, cyclists), 0);
}

TEST(SceneTest, SameSeedSameSceneOtherSeedOtherScene) {
  const Scene a = make_scene(preset("default"), 5);
  const Scene b = make_scene(preset("default"), 5);
  const Scene c = make_scene(preset("default"), 6);
  ASSERT_EQ(a.primitives.size(), b.primitives.size());
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    ASSERT_EQ(std::memcmp(&a.objects[i].box, &b.objects[i].box, sizeof(geometry::Box)), 0);
  }
  const bool differs =
      a.objects.size() != c.objects.size() ||
      std::memcmp(&a.objects[0].box, &c.objects[0].box, sizeof(geometry::Box)) != 0;
  EXPECT_TRUE(differs);
}

TEST(SimulateTest, SameSeedGivesTheSameBytes) {
  const io::Frame again = simulate_frame(preset("default"), SensorConfig{}, 2, "2");
  EXPECT_TRUE(same_frame(default_frames()[1], again));
  EXPECT_FALSE(same_frame(default_frames()[0], default_frames()[1]));
  // The render seed alone changes noise and dropout.
  const Scene scene = make_scene(preset("default"), 2);
  const io::Frame other_noise = render_frame(scene, SensorConfig{}, 99, "2");
  EXPECT_FALSE(same_bytes(other_noise.points, again.points));
}

TEST(SimulateTest, DefaultFrameLooksLikeAKittiScan) {
  for (const io::Frame& f : default_frames()) {
    std::printf("frame %s: %zu points, %zu objects\n", f.id.c_str(), f.points.size(),
                f.objects.size());
    EXPECT_GT(f.points.size(), 80000U);
    EXPECT_LT(f.points.size(), 130000U);
    ASSERT_TRUE(f.has_point_labels());
    ASSERT_TRUE(f.calib.has_value());
    int ground = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const auto& p = f.points[i];
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
      ASSERT_GE(p.intensity, 0.0F);
      ASSERT_LE(p.intensity, 1.0F);
      const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      ASSERT_GE(r, 1.0F - 1e-4F);
      ASSERT_LE(r, 120.0F + 1e-3F);
      const io::PointClass c = f.point_class[i];
      if (c == io::PointClass::road || c == io::PointClass::sidewalk ||
          c == io::PointClass::ground) {
        ++ground;
        // Slopes of at most 2 % and kerbs of at most 18 cm around -1.73.
        const float expected = -1.73F + 0.02F * (std::abs(p.x) + std::abs(p.y));
        ASSERT_LE(p.z, expected + 0.19F + 0.1F) << i;
      }
    }
    EXPECT_GT(ground, static_cast<int>(f.points.size() / 4));
  }
}

TEST(SimulateTest, ObjectPointsLieInTheirBoxesWithConsistentLabels) {
  int seen[3] = {0, 0, 0};
  for (const io::Frame& f : default_frames()) {
    std::vector<int> count(f.objects.size(), 0);
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const std::int32_t id = f.instance[i];
      if (id < 0) {
        ASSERT_NE(f.point_class[i], io::PointClass::car);
        ASSERT_NE(f.point_class[i], io::PointClass::pedestrian);
        ASSERT_NE(f.point_class[i], io::PointClass::cyclist);
        continue;
      }
      ASSERT_LT(static_cast<std::size_t>(id), f.objects.size());
      const io::Object& o = f.objects[static_cast<std::size_t>(id)];
      ASSERT_EQ(o.instance_id, id);
      ASSERT_EQ(f.point_class[i], class_of(o.type));
      // Range noise is 2 cm (sigma): 15 cm is beyond 7 sigma.
      ASSERT_TRUE(geometry::point_in_box(f.points[i], o.box, geometry::Region::box3d, 0.15F))
          << "point " << i << " of object " << id;
      ++count[static_cast<std::size_t>(id)];
    }
    for (std::size_t k = 0; k < f.objects.size(); ++k) {
      const io::Object& o = f.objects[k];
      EXPECT_EQ(o.num_points, count[k]);
      EXPECT_EQ(o.difficulty == io::Difficulty::unknown, o.num_points < 5);
      EXPECT_GE(o.occlusion, 0);
      EXPECT_LE(o.occlusion, 2);
      if (o.num_points >= 5) {
        ++seen[static_cast<int>(o.type)];
      }
    }
  }
  EXPECT_GT(seen[0], 0) << "no car seen";
  EXPECT_GT(seen[1], 0) << "no pedestrian seen";
  EXPECT_GT(seen[2], 0) << "no cyclist seen";
  EXPECT_GT(seen[0], seen[1]);  // cars are the common class, as in KITTI
}

TEST(SimulateTest, NoiselessPointsLieOnTheirBoxes) {
  SensorConfig exact;
  exact.range_noise = 0.0F;
  const io::Frame f = simulate_frame(preset("easy"), exact, 4, "4");
  std::size_t on_objects = 0;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    if (f.instance[i] >= 0) {
      ++on_objects;
      ASSERT_TRUE(geometry::point_in_box(f.points[i],
                                         f.objects[static_cast<std::size_t>(f.instance[i])].box,
                                         geometry::Region::box3d, 0.005F));
    }
  }
  EXPECT_GT(on_objects, 500U);
}

}  // namespace
}  // namespace mixsup::sim
