// mixsup sim: N frames of a named synthetic preset, written in the KITTI layout with point
// labels, so every other command reads them like real data.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "mixsup/eval/protocol_file.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/image.hpp"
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
};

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
    io::Frame frame =
        sim::simulate_frame(preset, randomized ? sim::randomized_sensor(seed_of_frame) : sensor,
                            seed_of_frame, frame_id(index));
    kitti::fill_image_fields(frame);
    kitti::write_frame(a.out, frame);
    points += frame.points.size();
    objects += frame.objects.size();
    progress.update(k + 1);
  }
  progress.finish();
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
  cmd->callback([a] { run_sim(*a); });
}

}  // namespace mixsup::cli
