// mixsup sim: N frames of a named synthetic preset, written in the KITTI layout with point
// labels, so every other command reads them like real data.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "mixsup/autolabel/masks.hpp"
#include "mixsup/eval/protocol_file.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/image.hpp"
#include "mixsup/sim/camera.hpp"
#include "mixsup/sim/rng.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"
#include "mixsup/sim/splits.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct SimArgs {
  std::string out;
  std::string preset = "default";
  std::size_t frames = 10;
  std::uint64_t seed = 0;
  std::size_t first = 0;
  std::string split;  // empty: --seed
  std::string sensor = "hdl64e";
  float mount_height = 0.0F;  // 0: the sensor preset's
  // The simulated front camera's segmenter masks (offline/sim/README.md "Camera and masks").
  std::string masks;  // empty: none
  bool masks_only = false;
  std::string mask_format = "png";
  std::uint64_t mask_seed = 0;
  bool no_faults = false;
  sim::MaskFaults faults;
  sim::CalibError calib_error;
};

// The segmenter's masks of one frame in the mask-file format of offline/autolabel.
autolabel::MaskImage mask_image(const sim::SegmenterMasks& s) {
  autolabel::MaskImage m(s.width, s.height);
  m.mask = s.mask;
  for (std::size_t p = 0; p < s.cls.size(); ++p) {
    m.cls[p] =
        s.cls[p] < 0
            ? std::uint8_t{0}
            : autolabel::mask_class_code(io::object_type(static_cast<io::ObjectClass>(s.cls[p])));
  }
  return m;
}

std::string frame_id(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", i);
  return buf;
}

void run_sim(const SimArgs& a) {
  std::uint64_t seed = a.seed;
  if (!a.split.empty()) {
    const std::optional<sim::Split> split = sim::parse_split(a.split);
    if (!split) {
      throw std::invalid_argument("unknown split '" + a.split +
                                  "' (valid: train, validation, test)");
    }
    seed = sim::split_seed(*split);
  }
  const sim::ScenePreset preset = sim::preset(a.preset);  // throws naming the valid presets
  const bool randomized = a.sensor == "randomized";
  if (randomized && a.mount_height > 0.0F) {
    throw std::invalid_argument(
        "--mount-height cannot be combined with --sensor randomized (it draws the height per "
        "frame)");
  }
  sim::SensorConfig sensor;
  try {
    sensor = randomized ? sim::randomized_sensor(0) : sim::sensor_preset(a.sensor);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + ", or randomized");
  }
  if (a.mount_height > 0.0F) {
    sensor.mount_height = a.mount_height;
  }
  sim::validate(sensor);
  const sim::MaskFaults faults = a.no_faults ? sim::no_mask_faults() : a.faults;
  sim::validate(faults);
  const auto mask_format = autolabel::parse_mask_format(a.mask_format);
  if (!mask_format) {
    throw std::invalid_argument("--mask-format must be png or json, not '" + a.mask_format + "'");
  }
  if (a.masks_only && a.masks.empty()) {
    throw std::invalid_argument("--masks-only needs --masks");
  }
  if (!a.masks.empty()) {
    std::filesystem::create_directories(a.masks);
  }
  std::filesystem::create_directories(a.out);
  // Its 2-D boxes are projections of a 360-degree world: `mixsup eval --protocol auto` must
  // pick the synthetic rules for it.
  eval::write_protocol_file(a.out, "synthetic");
  Progress progress("sim " + a.preset, a.frames);
  std::size_t points = 0;
  std::size_t objects = 0;
  for (std::size_t k = 0; k < a.frames; ++k) {
    const std::size_t index = a.first + k;
    // One seed per frame from the run's seed and the frame's index: frame i is the same
    // whether it is written alone or as part of a larger run.
    const std::uint64_t seed_of_frame = sim::frame_seed(seed, index);
    const sim::SensorConfig frame_sensor =
        randomized ? sim::randomized_sensor(seed_of_frame) : sensor;
    const sim::Scene scene = sim::make_scene(preset, seed_of_frame);
    if (!a.masks_only) {
      io::Frame frame = sim::render_frame(scene, frame_sensor, seed_of_frame, frame_id(index));
      kitti::fill_image_fields(frame);
      kitti::write_frame(a.out, frame);
      points += frame.points.size();
      objects += frame.objects.size();
    }
    if (!a.masks.empty()) {
      const std::uint64_t mask_seed = sim::mix_seed(a.mask_seed, index);
      const float height =
          frame_sensor.frame_height > 0.0F ? frame_sensor.frame_height : frame_sensor.mount_height;
      const sim::CameraMaps maps =
          sim::render_camera(scene, sim::synthetic_calib(), height, sim::kImageWidth,
                             sim::kImageHeight, sim::draw_calib_error(a.calib_error, mask_seed));
      autolabel::write_masks(a.masks, frame_id(index),
                             mask_image(sim::segment(scene, maps, faults, mask_seed)),
                             *mask_format);
    }
    progress.update(k + 1);
  }
  progress.finish();
  if (!a.masks.empty()) {
    std::printf(
        "wrote the front camera's masks (%s, mask seed %llu, calibration error %.3g cm / %.3g "
        "deg per axis, faults %s) to %s\n",
        a.mask_format.c_str(), static_cast<unsigned long long>(a.mask_seed),
        a.calib_error.translation_cm, a.calib_error.rotation_deg, a.no_faults ? "none" : "as given",
        a.masks.c_str());
    if (a.masks_only) {
      return;
    }
  }
  std::printf(
      "wrote %zu frames of preset '%s' (seed %llu, sensor %s, points %.2f m above the road) to "
      "%s: %.0f points and %.1f objects per frame\n",
      a.frames, a.preset.c_str(), static_cast<unsigned long long>(seed), a.sensor.c_str(),
      static_cast<double>(randomized ? sensor.frame_height : sensor.mount_height), a.out.c_str(),
      a.frames > 0 ? static_cast<double>(points) / static_cast<double>(a.frames) : 0.0,
      a.frames > 0 ? static_cast<double>(objects) / static_cast<double>(a.frames) : 0.0);
}

}  // namespace

void add_sim(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim",
                                 "Write N frames of a synthetic preset (KITTI layout plus "
                                 "per-point labels)");
  auto a = std::make_shared<SimArgs>();
  std::string presets;
  for (const auto name : sim::preset_names()) {
    presets += (presets.empty() ? "" : ", ") + std::string(name);
  }
  cmd->add_option("--out", a->out, "Data set folder to write (created if missing)")->required();
  cmd->add_option("--preset", a->preset, "Scene preset: " + presets)->capture_default_str();
  cmd->add_option("--frames", a->frames, "Number of frames")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  auto* seed = cmd->add_option("--seed", a->seed, "Seed of the run")->capture_default_str();
  cmd->add_option("--split", a->split,
                  "The split's seed instead of --seed: train (1000), validation (2000) or test "
                  "(3000); test frames are for final tables only")
      ->excludes(seed);
  cmd->add_option("--first", a->first, "Index of the first frame (its file name and seed)")
      ->capture_default_str();
  std::string sensors;
  for (const std::string& name : sim::sensor_preset_names()) {
    sensors += (sensors.empty() ? "" : ", ") + name;
  }
  cmd->add_option("--sensor", a->sensor,
                  "LiDAR beam pattern: " + sensors +
                      ", or randomized (one of hdl64e, hdl32e, os1-128 per frame, mounted "
                      "1.4-2.1 m high, some beams dead; points in the level frame 1.73 m up)")
      ->capture_default_str();
  cmd->add_option("--mount-height", a->mount_height,
                  "Sensor height above the road in metres (default: 1.73, KITTI's)")
      ->check(CLI::Range(0.1F, 10.0F));
  cmd->add_option("--masks", a->masks,
                  "Also write the front camera's segmenter masks here (KITTI P2 geometry, "
                  "offline/autolabel's mask format)");
  cmd->add_flag("--masks-only", a->masks_only,
                "Write only the masks (the same scenes: for another fault setting of a data set "
                "already written)");
  cmd->add_option("--mask-format", a->mask_format, "png (instance + class PNG) or json (RLE)")
      ->capture_default_str();
  cmd->add_option("--mask-seed", a->mask_seed, "Seed of the mask faults and calibration error")
      ->capture_default_str();
  cmd->add_flag("--no-mask-faults", a->no_faults, "True masks: every fault below off");
  const auto prob = CLI::Range(0.0, 1.0);
  sim::MaskFaults& f = a->faults;
  cmd->add_option("--over-segment", f.over_segment,
                  "Probability an object's mask splits into two along its parts")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--bleed", f.bleed, "Probability a mask bleeds over farther surfaces")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--bleed-pixels", f.bleed_pixels, "How far a mask bleeds (pixels)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  cmd->add_option("--bleed-depth", f.bleed_depth,
                  "A bleeding mask takes pixels more than this much farther (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--miss-far", f.miss_far, "Probability an object beyond --miss-far-m is missed")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--miss-far-m", f.miss_far_m, "Distance of a far object (m, BEV)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--miss-small", f.miss_small,
                  "Probability an object under --miss-small-pixels is missed")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--miss-small-pixels", f.miss_small_pixels, "Size of a small object (pixels)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--false-mask", f.false_mask,
                  "Probability a clutter part of >= 100 pixels gets a false mask")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--confusion", f.confusion, "Probability a mask takes another class")
      ->capture_default_str()
      ->check(prob);
  cmd->add_option("--calib-error-cm", a->calib_error.translation_cm,
                  "Camera position error, U[-x, x] cm per axis")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 200.0));
  cmd->add_option("--calib-error-deg", a->calib_error.rotation_deg,
                  "Camera rotation error, U[-x, x] degrees per axis")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 20.0));
  cmd->callback([a] { run_sim(*a); });
}

}  // namespace mixsup::cli
