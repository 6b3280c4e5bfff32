#pragma once
// A spinning multi-beam LiDAR that ray-casts a Scene exactly: for every (column, beam) ray the
// nearest surface of the ground or of any primitive, then range noise, dropout and an
// intensity from the surface's reflectivity and the angle of incidence. Output is an io::Frame
// in the LiDAR frame (origin at the sensor, ground at about z = -mount_height) with per-point
// instance ids and classes and one Object per label object of the scene.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/io/difficulty.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/sim/scene.hpp"

namespace mixsup::sim {

// Velodyne HDL-64E-like: 32 upper lasers from +2 to -8.33 degrees (1/3 degree apart) and 32
// lower ones from -8.83 to -24.9 degrees (about 0.52 degrees apart).
[[nodiscard]] std::vector<float> hdl64e_elevations_deg();

// Velodyne HDL-32E: 32 lasers from +10.67 to -30.67 degrees, 4/3 degree apart.
[[nodiscard]] std::vector<float> hdl32e_elevations_deg();
// Velodyne VLP-16: 16 lasers from +15 to -15 degrees, 2 degrees apart.
[[nodiscard]] std::vector<float> vlp16_elevations_deg();
// Ouster OS1-128 (uniform beam spacing): 128 beams over +22.5 .. -22.5 degrees.
[[nodiscard]] std::vector<float> os1_128_elevations_deg();

struct SensorConfig {
  std::vector<float> elevation_deg = hdl64e_elevations_deg();  // one entry per beam
  int columns = 2000;          // azimuth steps per turn: 0.18 degrees
  float mount_height = 1.73F;  // metres above the road under the sensor
  float min_range = 1.0F;      // returns nearer or farther are not kept
  float max_range = 120.0F;
  float range_noise = 0.02F;  // gaussian sigma along the ray, metres
  float dropout = 0.02F;      // probability to lose any return (materials add their own)
  // 0: points and boxes in the sensor's frame (the road at z = -mount_height). Otherwise in a
  // level frame this high above the road: a sensor mounted elsewhere then changes only where
  // its beams land, as for a model whose node moves points into its own frame.
  float frame_height = 0.0F;
};

// Throws std::invalid_argument naming the bad field.
void validate(const SensorConfig& config);

// A named sensor (offline/sim/README.md has the table): "hdl64e" (the default config),
// "hdl32e", "vlp16", "os1-128". Throws std::invalid_argument naming the valid names.
[[nodiscard]] SensorConfig sensor_preset(std::string_view name);
[[nodiscard]] std::vector<std::string> sensor_preset_names();

// A sensor drawn from the seed (README "Randomized sensor"): the beam table of hdl64e, hdl32e or
// os1-128 (vlp16 stays unseen), mounted 1.4-2.1 m high, up to 10 % of its beams dead, range
// noise 1-4 cm and dropout 1-5 %, with points in the level frame 1.73 m above the road.
[[nodiscard]] SensorConfig randomized_sensor(std::uint64_t seed);

// KITTI's definitions, restated for synthetic objects (offline/sim/README.md):
// visible fraction = rays that see the object first / rays that would hit it with nothing else
// in the world; occlusion 0 (>= easy_visible), 1 (>= moderate_visible) or 2; difficulty by
// BEV distance and occlusion, unknown below min_points.
using DifficultyRules = io::SyntheticDifficultyRules;

[[nodiscard]] int occlusion_level(float visible_fraction,
                                  const DifficultyRules& rules = {}) noexcept;

// The calibration written with synthetic frames: KITTI's P2, R0_rect and Tr_velo_to_cam of
// training frame 000000, so camera-frame labels and 2-D boxes look like KITTI's.
[[nodiscard]] io::Calib synthetic_calib();

// seed drives noise and dropout only; the scene is fixed. Objects keep their instance ids;
// every object of the scene is listed, those with fewer than rules.min_points points as
// Difficulty::unknown. truncation, alpha and bbox2d stay 0: the KITTI writer fills them.
[[nodiscard]] io::Frame render_frame(const Scene& scene, const SensorConfig& sensor,
                                     std::uint64_t seed, std::string id,
                                     const DifficultyRules& rules = {});

// make_scene(preset, seed) seen by the sensor with the same seed.
[[nodiscard]] io::Frame simulate_frame(const ScenePreset& preset, const SensorConfig& sensor,
                                       std::uint64_t seed, std::string id);

}  // namespace mixsup::sim
