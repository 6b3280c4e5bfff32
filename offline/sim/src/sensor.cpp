// The ray caster. Primitives are binned by the azimuth columns their bounds cover and sorted
// near to far within each column; a ray first meets the ground analytically, then tests only its
// column's primitives whose elevation span holds the beam, and stops as soon as the next
// primitive's nearest horizontal distance is beyond the best hit so far.

#include "mixsup/sim/sensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "mixsup/sim/rng.hpp"

#include "appearance.hpp"

namespace mixsup::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kAnglePad = 1e-5F;

struct Extent {
  float dmin = 0.0F;  // nearest horizontal distance of the bounds from the sensor
  float e_lo = 0.0F;  // elevation span, radians
  float e_hi = 0.0F;
  bool all_columns = false;
  int j_lo = 0;  // column span (may run past either end: wrap modulo columns)
  int j_hi = -1;
};

double wrap(double a) {
  while (a > kPi) {
    a -= 2.0 * kPi;
  }
  while (a <= -kPi) {
    a += 2.0 * kPi;
  }
  return a;
}

// The angular window of an axis-aligned box (relative to the sensor).
Extent extent_of(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int columns) {
  Extent e;
  const auto gap = [](float l, float h) { return l > 0.0F ? l : (h < 0.0F ? -h : 0.0F); };
  const float dx = gap(lo.x(), hi.x());
  const float dy = gap(lo.y(), hi.y());
  e.dmin = std::hypot(dx, dy);
  const float dmax = std::hypot(std::max(std::abs(lo.x()), std::abs(hi.x())),
                                std::max(std::abs(lo.y()), std::abs(hi.y())));
  e.e_hi = std::atan2(hi.z(), hi.z() >= 0.0F ? e.dmin : dmax) + kAnglePad;
  e.e_lo = std::atan2(lo.z(), lo.z() >= 0.0F ? dmax : e.dmin) - kAnglePad;
  if (e.dmin <= 0.0F) {
    e.all_columns = true;
    return e;
  }
  const double centre = std::atan2(0.5 * (lo.y() + hi.y()), 0.5 * (lo.x() + hi.x()));
  double a_lo = kPi;
  double a_hi = -kPi;
  for (const float x : {lo.x(), hi.x()}) {
    for (const float y : {lo.y(), hi.y()}) {
      const double d = wrap(std::atan2(y, x) - centre);
      a_lo = std::min(a_lo, d);
      a_hi = std::max(a_hi, d);
    }
  }
  const double step = 2.0 * kPi / columns;
  e.j_lo = static_cast<int>(std::floor((centre + a_lo) / step));
  e.j_hi = static_cast<int>(std::ceil((centre + a_hi) / step));
  e.all_columns = e.j_hi - e.j_lo + 1 >= columns;
  return e;
}

template <typename F>
void for_each_column(const Extent& e, int columns, F&& f) {
  if (e.all_columns) {
    for (int j = 0; j < columns; ++j) {
      f(j);
    }
    return;
  }
  for (int j = e.j_lo; j <= e.j_hi; ++j) {
    f(((j % columns) + columns) % columns);
  }
}

struct Entry {
  float dmin;
  float e_lo;
  float e_hi;
  std::uint32_t prim;
};

Material ground_material(const Ground& g, const GroundHit& h) {
  if (h.marking) {
    return g.marking;
  }
  switch (h.surface) {
    case Surface::road:
      return g.road;
    case Surface::sidewalk:
      return g.sidewalk;
    case Surface::terrain:
      return g.terrain;
  }
  return g.terrain;
}

io::PointClass ground_class(Surface s) {
  switch (s) {
    case Surface::road:
      return io::PointClass::road;
    case Surface::sidewalk:
      return io::PointClass::sidewalk;
    case Surface::terrain:
      return io::PointClass::ground;
  }
  return io::PointClass::ground;
}

}  // namespace

std::vector<float> hdl64e_elevations_deg() {
  std::vector<float> e;
  e.reserve(64);
  for (int i = 0; i < 32; ++i) {
    e.push_back(static_cast<float>(2.0 - i / 3.0));
  }
  for (int i = 0; i < 32; ++i) {
    e.push_back(static_cast<float>(-8.83 + (-24.9 + 8.83) * i / 31.0));
  }
  return e;
}

namespace {
std::vector<float> evenly(int n, double top, double bottom) {
  std::vector<float> e;
  e.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    e.push_back(static_cast<float>(top + (bottom - top) * i / (n - 1)));
  }
  return e;
}
}  // namespace

std::vector<float> hdl32e_elevations_deg() {
  return evenly(32, 10.67, -30.67);
}

std::vector<float> vlp16_elevations_deg() {
  return evenly(16, 15.0, -15.0);
}

std::vector<float> os1_128_elevations_deg() {
  return evenly(128, 22.5, -22.5);
}

std::vector<std::string> sensor_preset_names() {
  return {"hdl64e", "hdl32e", "vlp16", "os1-128"};
}

SensorConfig sensor_preset(std::string_view name) {
  SensorConfig c;  // HDL-64E: the defaults
  if (name == "hdl64e") {
    return c;
  }
  if (name == "hdl32e") {
    c.elevation_deg = hdl32e_elevations_deg();
    c.columns = 2250;  // 0.16 degrees at 10 Hz
    c.max_range = 100.0F;
    return c;
  }
  if (name == "vlp16") {
    c.elevation_deg = vlp16_elevations_deg();
    c.columns = 1800;  // 0.2 degrees at 10 Hz
    c.max_range = 100.0F;
    return c;
  }
  if (name == "os1-128") {
    c.elevation_deg = os1_128_elevations_deg();
    c.columns = 2048;
    return c;
  }
  std::string valid;
  for (const std::string& n : sensor_preset_names()) {
    valid += (valid.empty() ? "" : ", ") + n;
  }
  throw std::invalid_argument("unknown sensor '" + std::string(name) + "' (valid: " + valid + ")");
}

SensorConfig randomized_sensor(std::uint64_t seed) {
  Rng rng(mix_seed(seed, 3));
  static constexpr std::array<std::string_view, 3> kBases{"hdl64e", "hdl32e", "os1-128"};
  SensorConfig c = sensor_preset(kBases[static_cast<std::size_t>(rng.uniform_int(0, 2))]);
  c.mount_height = static_cast<float>(rng.uniform(1.4, 2.1));
  c.frame_height = 1.73F;
  const double dead = rng.uniform(0.0, 0.1);
  std::vector<float> alive;
  alive.reserve(c.elevation_deg.size());
  for (const float e : c.elevation_deg) {
    if (!rng.bernoulli(dead)) {
      alive.push_back(e);
    }
  }
  if (!alive.empty()) {
    c.elevation_deg = std::move(alive);
  }
  c.range_noise = static_cast<float>(rng.uniform(0.01, 0.04));
  c.dropout = static_cast<float>(rng.uniform(0.01, 0.05));
  return c;
}

void validate(const SensorConfig& c) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("SensorConfig: " + what);
  };
  if (c.elevation_deg.empty()) {
    fail("elevation_deg is empty (need one entry per beam)");
  }
  for (const float e : c.elevation_deg) {
    if (!(e > -90.0F && e < 90.0F)) {
      fail("elevation " + std::to_string(e) + " deg is outside (-90, 90)");
    }
  }
  if (c.columns < 1) {
    fail("columns = " + std::to_string(c.columns) + " must be >= 1");
  }
  if (!(c.mount_height >= 0.0F) || !std::isfinite(c.mount_height)) {
    fail("mount_height = " + std::to_string(c.mount_height) + " must be finite and >= 0");
  }
  if (!(c.min_range >= 0.0F && c.max_range > c.min_range) || !std::isfinite(c.max_range)) {
    fail("ranges [" + std::to_string(c.min_range) + ", " + std::to_string(c.max_range) +
         "] must satisfy 0 <= min_range < max_range < inf");
  }
  if (!(c.range_noise >= 0.0F) || !std::isfinite(c.range_noise)) {
    fail("range_noise = " + std::to_string(c.range_noise) + " must be finite and >= 0");
  }
  if (!(c.frame_height >= 0.0F) || !std::isfinite(c.frame_height)) {
    fail("frame_height = " + std::to_string(c.frame_height) + " must be finite and >= 0");
  }
  if (!(c.dropout >= 0.0F && c.dropout <= 1.0F)) {
    fail("dropout = " + std::to_string(c.dropout) + " must lie in [0, 1]");
  }
}

int occlusion_level(float visible_fraction, const DifficultyRules& rules) noexcept {
  if (visible_fraction >= rules.easy_visible) {
    return 0;
  }
  return visible_fraction >= rules.moderate_visible ? 1 : 2;
}

io::Calib synthetic_calib() {
  io::Calib c;
  c.p2 << 7.070493e+02, 0.0, 6.040814e+02, 4.575831e+01,  //
      0.0, 7.070493e+02, 1.805066e+02, -3.454157e-01,     //
      0.0, 0.0, 1.0, 4.981016e-03;
  c.r0_rect << 9.999128e-01, 1.009263e-02, -8.511932e-03,  //
      -1.012729e-02, 9.999406e-01, -4.037671e-03,          //
      8.470675e-03, 4.123522e-03, 9.999556e-01;
  c.tr_velo_to_cam << 6.927964e-03, -9.999722e-01, -2.757829e-03, -2.457729e-02,  //
      -1.162982e-03, 2.749836e-03, -9.999955e-01, -6.127237e-02,                  //
      9.999753e-01, 6.931141e-03, -1.143899e-03, -3.321029e-01;
  return c;
}

io::Frame render_frame(const Scene& scene, const SensorConfig& sensor, std::uint64_t seed,
                       std::string id, const DifficultyRules& rules) {
  validate(sensor);
  const int columns = sensor.columns;
  const auto beams = static_cast<int>(sensor.elevation_deg.size());
  const Eigen::Vector3f origin(0.0F, 0.0F, sensor.mount_height);
  const float max_range = sensor.max_range;
  // Points and boxes go into the frame frame_height above the road when one is asked for.
  const float frame_z = sensor.frame_height > 0.0F ? sensor.frame_height : sensor.mount_height;
  const float z_shift = sensor.mount_height - frame_z;

  std::vector<float> elev(static_cast<std::size_t>(beams));
  std::vector<float> ce(elev.size());
  std::vector<float> se(elev.size());
  for (std::size_t b = 0; b < elev.size(); ++b) {
    const double e = static_cast<double>(sensor.elevation_deg[b]) * kPi / 180.0;
    elev[b] = static_cast<float>(e);
    ce[b] = static_cast<float>(std::cos(e));
    se[b] = static_cast<float>(std::sin(e));
  }
  std::vector<float> ca(static_cast<std::size_t>(columns));
  std::vector<float> sa(ca.size());
  for (int j = 0; j < columns; ++j) {
    const double a = 2.0 * kPi * j / columns;
    ca[static_cast<std::size_t>(j)] = static_cast<float>(std::cos(a));
    sa[static_cast<std::size_t>(j)] = static_cast<float>(std::sin(a));
  }

  // Bin the primitives by column.
  const std::vector<Primitive>& prims = scene.primitives;
  std::vector<Eigen::Vector3f> origin_unit(prims.size());
  std::vector<Extent> extents(prims.size());
  std::vector<std::uint32_t> start(static_cast<std::size_t>(columns) + 1, 0);
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const Primitive& p = prims[i];
    origin_unit[i] = p.inv * (origin - p.c);
    extents[i] = extent_of(p.lo - origin, p.hi - origin, columns);
    if (extents[i].dmin > max_range) {
      continue;
    }
    for_each_column(extents[i], columns, [&](int j) { ++start[static_cast<std::size_t>(j) + 1]; });
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(columns); ++j) {
    start[j + 1] += start[j];
  }
  std::vector<Entry> entries(start.back());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const Extent& e = extents[i];
      if (e.dmin > max_range) {
        continue;
      }
      for_each_column(e, columns, [&](int j) {
        entries[fill[static_cast<std::size_t>(j)]++] = {e.dmin, e.e_lo, e.e_hi,
                                                        static_cast<std::uint32_t>(i)};
      });
    }
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(columns); ++j) {
    std::sort(entries.begin() + start[j], entries.begin() + start[j + 1],
              [](const Entry& a, const Entry& b) {
                return a.dmin < b.dmin || (a.dmin == b.dmin && a.prim < b.prim);
              });
  }

  io::Frame frame;
  frame.id = std::move(id);
  frame.calib = synthetic_calib();
  const std::size_t rays = static_cast<std::size_t>(columns) * elev.size();
  frame.points.reserve(rays);
  frame.instance.reserve(rays);
  frame.point_class.reserve(rays);
  // The instance each ray sees first, before dropout and noise: the visibility pass needs it.
  std::vector<std::int32_t> first_seen(rays, -1);
  std::vector<std::int32_t> points_of(scene.objects.size(), 0);

  Rng rng(mix_seed(seed, 1));
  // The kitti appearance's own stream, so that the lambertian worlds keep their draws.
  const bool kitti_look = scene.appearance == Appearance::kitti;
  Rng look_rng(mix_seed(seed, 2));
  for (std::size_t j = 0; j < static_cast<std::size_t>(columns); ++j) {
    for (std::size_t b = 0; b < elev.size(); ++b) {
      const Eigen::Vector3f d(ce[b] * ca[j], ce[b] * sa[j], se[b]);
      const GroundHit ground = intersect_ground(scene.ground, origin, d, max_range);
      float t = std::min(ground.t, max_range);
      float horizontal = t * ce[b];
      std::int64_t hit = -1;
      for (std::uint32_t k = start[j]; k < start[j + 1]; ++k) {
        const Entry& e = entries[k];
        if (e.dmin > horizontal) {
          break;
        }
        if (elev[b] < e.e_lo || elev[b] > e.e_hi) {
          continue;
        }
        const float th = intersect_unit(prims[e.prim], origin_unit[e.prim], d, 1e-4F, t);
        if (th < t) {
          t = th;
          horizontal = th * ce[b];
          hit = e.prim;
        }
      }
      // Draw for every ray, hit or not, so that the noise of one ray does not depend on others.
      const double u_drop = rng.uniform();
      const double noise = rng.normal();
      const double u_zero = kitti_look ? look_rng.uniform() : 0.0;
      const double jitter = kitti_look ? look_rng.normal() : 0.0;
      if (hit < 0 && !(ground.t < max_range)) {
        continue;
      }
      Material material;
      io::PointClass cls = io::PointClass::ground;
      std::int32_t instance = -1;
      Eigen::Vector3f normal;
      if (hit >= 0) {
        const Primitive& p = prims[static_cast<std::size_t>(hit)];
        material = p.material;
        cls = p.point_class;
        instance = p.instance;
        normal = surface_normal(p, origin + t * d);
      } else {
        material = ground_material(scene.ground, ground);
        cls = ground_class(ground.surface);
        normal = ground.normal;
      }
      first_seen[j * elev.size() + b] = instance;
      if (u_drop < static_cast<double>(sensor.dropout + material.dropout)) {
        continue;
      }
      const float r = t + static_cast<float>(sensor.range_noise * noise);
      if (r < sensor.min_range || r > max_range) {
        continue;
      }
      const float incidence = std::abs(normal.dot(d));
      const float intensity =
          kitti_look
              ? detail::kitti_intensity(material.reflectivity, incidence, r, cls, u_zero, jitter)
              : std::clamp(material.reflectivity * incidence, 0.0F, 1.0F);
      frame.points.push_back({r * d.x(), r * d.y(), r * d.z() + z_shift, intensity});
      frame.instance.push_back(instance);
      frame.point_class.push_back(cls);
      if (instance >= 0 && static_cast<std::size_t>(instance) < points_of.size()) {
        ++points_of[static_cast<std::size_t>(instance)];
      }
    }
  }

  // Visibility: rays that would hit the object alone, and how many of them saw it first.
  frame.objects.reserve(scene.objects.size());
  for (const SceneObject& obj : scene.objects) {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(kNoHit);
    Eigen::Vector3f hi = Eigen::Vector3f::Constant(-kNoHit);
    for (std::uint32_t i = obj.first; i < obj.first + obj.count; ++i) {
      lo = lo.cwiseMin(prims[i].lo);
      hi = hi.cwiseMax(prims[i].hi);
    }
    int unoccluded = 0;
    int visible = 0;
    if (obj.count > 0) {
      const Extent e = extent_of(lo - origin, hi - origin, columns);
      for_each_column(e, columns, [&](int jc) {
        const auto j = static_cast<std::size_t>(jc);
        for (std::size_t b = 0; b < elev.size(); ++b) {
          if (elev[b] < e.e_lo || elev[b] > e.e_hi) {
            continue;
          }
          const Eigen::Vector3f d(ce[b] * ca[j], ce[b] * sa[j], se[b]);
          float t = max_range;
          for (std::uint32_t i = obj.first; i < obj.first + obj.count; ++i) {
            t = std::min(t, intersect_unit(prims[i], origin_unit[i], d, 1e-4F, t));
          }
          if (t < max_range) {
            ++unoccluded;
            visible += first_seen[j * elev.size() + b] == obj.instance_id ? 1 : 0;
          }
        }
      });
    }
    const float fraction =
        unoccluded > 0 ? static_cast<float>(visible) / static_cast<float>(unoccluded) : 0.0F;
    io::Object o;
    o.type = obj.type;
    o.box = obj.box;
    o.box.z -= frame_z;
    o.instance_id = obj.instance_id;
    const auto idx = static_cast<std::size_t>(obj.instance_id);
    o.num_points = idx < points_of.size() ? points_of[idx] : 0;
    o.occlusion = occlusion_level(fraction, rules);
    o.difficulty =
        io::synthetic_difficulty(std::hypot(o.box.x, o.box.y), o.occlusion, o.num_points, rules);
    frame.objects.push_back(o);
  }
  return frame;
}

io::Frame simulate_frame(const ScenePreset& preset, const SensorConfig& sensor, std::uint64_t seed,
                         std::string id) {
  return render_frame(make_scene(preset, seed), sensor, seed, std::move(id));
}

}  // namespace mixsup::sim
