// mixsup eval: KITTI-style AP of a folder of KITTI result files against a data set's labels;
// prints the table and writes the JSON summary beside it.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "mixsup/eval/devkit_files.hpp"
#include "mixsup/eval/evaluate.hpp"
#include "mixsup/eval/heading.hpp"
#include "mixsup/eval/protocol_file.hpp"
#include "mixsup/eval/report.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/model/detector_file.hpp"

#include "commands.hpp"
#include "eval_region.hpp"

namespace mixsup::cli {
namespace {

struct EvalArgs {
  std::string data;
  std::string results;
  std::string json;
  std::string protocol = "auto";
  bool loose = false;
  std::string min_height = "protocol";
  std::string dont_care = "protocol";
  std::size_t limit = 0;
  std::string grid_of;
};

// --protocol auto: what the data set's eval_protocol.txt says, else kitti. Printed first, so
// a reader of the table knows which rules made it.
std::string resolve_protocol(const EvalArgs& a) {
  if (a.protocol == "kitti" || a.protocol == "synthetic") {
    std::printf("protocol: %s (--protocol)\n", a.protocol.c_str());
    return a.protocol;
  }
  if (a.protocol != "auto") {
    throw std::invalid_argument("--protocol must be auto, kitti or synthetic, not '" + a.protocol +
                                "'");
  }
  if (const std::optional<std::string> p = eval::read_protocol_file(a.data)) {
    std::printf("protocol: %s (auto: %s/%s)\n", p->c_str(), a.data.c_str(),
                eval::kProtocolFileName);
    return *p;
  }
  std::printf("protocol: kitti (auto: %s has no %s)\n", a.data.c_str(), eval::kProtocolFileName);
  return "kitti";
}

eval::EvalConfig synthetic_config(const EvalArgs& a) {
  eval::EvalConfig cfg = eval::EvalConfig::synthetic();
  if (a.loose) {
    cfg.iou = eval::loose_thresholds();
  }
  if (a.min_height == "on") {
    cfg.detection_min_height = true;
  } else if (a.min_height == "off") {
    cfg.detection_min_height = false;
  } else if (a.min_height != "protocol") {
    throw std::invalid_argument("--min-height must be protocol, on or off, not '" + a.min_height +
                                "'");
  }
  if (a.dont_care == "image_box" || a.dont_care == "protocol") {
    cfg.dont_care = eval::DontCareRule::image_box;
  } else if (a.dont_care == "none") {
    cfg.dont_care = eval::DontCareRule::none;
  } else {
    throw std::invalid_argument("--dont-care must be protocol, image_box or none, not '" +
                                a.dont_care + "'");
  }
  return cfg;
}

eval::devkit::Options kitti_options(const EvalArgs& a) {
  eval::devkit::Options o = a.loose ? eval::devkit::Options::loose() : eval::devkit::Options{};
  if (a.min_height != "protocol" && a.min_height != "on") {
    throw std::invalid_argument("--min-height " + a.min_height +
                                ": the KITTI devkit always applies its min-height rule; use "
                                "--protocol synthetic to turn it off");
  }
  if (a.dont_care == "image_box") {
    o.dont_care_2d_in_3d = true;  // a named difference from the devkit
  } else if (a.dont_care != "protocol") {
    throw std::invalid_argument(
        "--dont-care with --protocol kitti must be protocol (the "
        "devkit's rule) or image_box, not '" +
        a.dont_care + "'");
  }
  if (!a.grid_of.empty()) {
    throw std::invalid_argument(
        "--grid-of works on LiDAR-frame boxes: use it with --protocol synthetic");
  }
  return o;
}

// Fails before any evaluation when the summary could not be written.
void check_writable(const std::filesystem::path& json) {
  std::error_code ec;
  if (std::filesystem::is_directory(json, ec)) {
    throw std::runtime_error("--json " + json.string() + ": is a directory");
  }
  const bool existed = std::filesystem::exists(json, ec);
  {
    std::ofstream probe(json, std::ios::app);
    if (!probe) {
      throw std::runtime_error("--json " + json.string() + ": cannot be written");
    }
  }
  if (!existed) {
    std::filesystem::remove(json, ec);
  }
}

void run_kitti(const EvalArgs& a, const std::filesystem::path& json) {
  const eval::devkit::Options options = kitti_options(a);
  check_writable(json);
  const eval::devkit::LoadedFrames loaded = eval::devkit::load_frames(a.data, a.results, a.limit);
  if (loaded.devkit_layout) {
    std::printf("results: %s (the devkit's RESULTS/data layout)\n", loaded.results_dir.c_str());
  }
  if (loaded.missing_files > 0) {
    std::fprintf(stderr, "mixsup eval: %zu of %zu frames have no result file (no detections)\n",
                 loaded.missing_files, loaded.frames.size());
  }
  if (!loaded.unmatched_files.empty()) {
    std::fprintf(stderr, "mixsup eval: %zu result files match no frame of %s (first: %s.txt)\n",
                 loaded.unmatched_files.size(), a.data.c_str(),
                 loaded.unmatched_files.front().c_str());
  }
  const eval::devkit::Result r = eval::devkit::evaluate(loaded.frames, options);
  std::fputs(eval::devkit::format_table(r).c_str(), stdout);
  eval::devkit::write_json(json, r);
  std::printf("\nJSON summary: %s\n", json.c_str());
}

void run_eval(const EvalArgs& a) {
  const std::filesystem::path json = a.json.empty() ? std::filesystem::path(a.results) / "eval.json"
                                                    : std::filesystem::path(a.json);
  if (resolve_protocol(a) == "kitti") {
    run_kitti(a, json);
    return;
  }
  const eval::EvalConfig cfg = synthetic_config(a);
  check_writable(json);
  eval::GroundTruth gt = eval::load_ground_truth(a.data, a.limit);
  eval::ResultFolder res = eval::read_result_folder(a.results, gt.ids, gt.calibs);
  if (!a.grid_of.empty()) {
    model::FrozenDetector model;
    if (const weights::Error e = model::load_frozen_detector(a.grid_of, model); !e.ok()) {
      throw std::runtime_error("--grid-of: " + e.message());
    }
    restrict_to_grid(model.config.grid, gt.objects, res.predictions);
  }
  if (res.missing_files > 0) {
    std::fprintf(stderr, "mixsup eval: %zu of %zu frames have no result file (no detections)\n",
                 res.missing_files, gt.ids.size());
  }
  if (!res.unmatched_files.empty()) {
    std::fprintf(stderr, "mixsup eval: %zu result files match no frame of %s (first: %s.txt)\n",
                 res.unmatched_files.size(), a.data.c_str(), res.unmatched_files.front().c_str());
  }
  const eval::EvalResult r =
      eval::evaluate(std::span<const std::vector<io::Object>>(gt.objects),
                     std::span<const std::vector<io::Object>>(res.predictions), cfg);
  std::fputs(eval::format_table(r).c_str(), stdout);
  std::vector<eval::FrameObjects> frames;
  for (std::size_t f = 0; f < gt.objects.size(); ++f) {
    frames.push_back({gt.objects[f], res.predictions[f]});
  }
  const auto flips = eval::heading_flips(frames, cfg);
  std::printf(
      "\nheading flips (|yaw error| > 90 degrees) of matched objects, all / >= 20 points:\n");
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const eval::HeadingStats& h = flips[static_cast<std::size_t>(c)];
    std::printf("  %-10s %5.1f %% of %zu / %5.1f %% of %zu\n",
                std::string(io::name(static_cast<io::ObjectClass>(c))).c_str(), 100.0 * h.rate(),
                h.matched, 100.0 * h.dense_rate(), h.matched_dense);
  }
  eval::write_json(json, r);
  std::printf("\nJSON summary: %s\n", json.c_str());
}

}  // namespace

void add_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "KITTI AP (R40, R11) of KITTI result files against a data set: 2D, AOS, BEV, 3D");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--data", a->data, "Data set folder with the ground truth (KITTI layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results,
                  "Folder of KITTI result files NNNNNN.txt (label_2 columns + score); a missing "
                  "file is a frame without detections")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--json", a->json, "JSON summary to write (default: RESULTS/eval.json)");
  cmd->add_option("--protocol", a->protocol,
                  "kitti (the official devkit's evaluate_object.cpp, rule for rule: 2D, AOS, "
                  "BEV, 3D), synthetic (the simulator's difficulty, no min-height rule, "
                  "LiDAR-frame IoU), or auto (what DATA/eval_protocol.txt says, else kitti)")
      ->capture_default_str();
  cmd->add_flag("--loose", a->loose,
                "Loose IoU thresholds (Car 0.5, Pedestrian 0.25, Cyclist 0.25) instead of 0.7 / "
                "0.5 / 0.5");
  cmd->add_option("--min-height", a->min_height,
                  "Ignore detections lower than the level's 2-D min height: protocol, on, off")
      ->capture_default_str();
  cmd->add_option("--dont-care", a->dont_care,
                  "protocol (kitti: the devkit's rule, which in BEV/3D never fires; synthetic: "
                  "image_box), image_box (detections mostly inside a DontCare 2-D box are "
                  "ignored, in every metric), none")
      ->capture_default_str();
  cmd->add_option("--grid-of", a->grid_of,
                  "Frozen weights: evaluate only inside that detector's grid (ground truth "
                  "outside is ignored, detections outside dropped), as `compare` does");
  cmd->add_option("--limit", a->limit, "Evaluate only the first N frames (0: all)")
      ->capture_default_str();
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace mixsup::cli
