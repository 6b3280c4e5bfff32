// mixsup eval: KITTI-style AP of a folder of KITTI result files against a data set's labels;
// prints the table and writes the JSON summary beside it.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include "mixsup/eval/evaluate.hpp"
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
  std::string dont_care = "image_box";
  std::size_t limit = 0;
  std::string grid_of;
};

// Synthetic data sets carry point labels; real KITTI never does.
bool is_synthetic(const std::filesystem::path& data) {
  std::error_code ec;
  return std::filesystem::is_directory(data / "point_labels", ec);
}

eval::EvalConfig make_config(const EvalArgs& a) {
  eval::EvalConfig cfg;
  if (a.protocol == "kitti") {
    cfg = eval::EvalConfig::kitti();
  } else if (a.protocol == "synthetic") {
    cfg = eval::EvalConfig::synthetic();
  } else if (a.protocol == "auto") {
    cfg = is_synthetic(a.data) ? eval::EvalConfig::synthetic() : eval::EvalConfig::kitti();
  } else {
    throw std::invalid_argument("--protocol must be auto, kitti or synthetic, not '" + a.protocol +
                                "'");
  }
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
  if (a.dont_care == "image_box") {
    cfg.dont_care = eval::DontCareRule::image_box;
  } else if (a.dont_care == "none") {
    cfg.dont_care = eval::DontCareRule::none;
  } else {
    throw std::invalid_argument("--dont-care must be image_box or none, not '" + a.dont_care + "'");
  }
  return cfg;
}

void run_eval(const EvalArgs& a) {
  const eval::EvalConfig cfg = make_config(a);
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
  const std::filesystem::path json = a.json.empty() ? std::filesystem::path(a.results) / "eval.json"
                                                    : std::filesystem::path(a.json);
  eval::write_json(json, r);
  std::printf("\nJSON summary: %s\n", json.c_str());
}

}  // namespace

void add_eval(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "KITTI-style 3D and BEV AP (R40, R11) of KITTI result files against a data set");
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
                  "kitti (difficulty from the 2-D fields, min-height rule), synthetic (the "
                  "simulator's difficulty, no min-height rule), or auto (synthetic when the data "
                  "set has point_labels/)")
      ->capture_default_str();
  cmd->add_flag("--loose", a->loose,
                "Loose IoU thresholds (Car 0.5, Pedestrian 0.25, Cyclist 0.25) instead of 0.7 / "
                "0.5 / 0.5");
  cmd->add_option("--min-height", a->min_height,
                  "Ignore detections lower than the level's 2-D min height: protocol, on, off")
      ->capture_default_str();
  cmd->add_option("--dont-care", a->dont_care,
                  "image_box: detections mostly inside a DontCare 2-D box are ignored; none")
      ->capture_default_str();
  cmd->add_option("--grid-of", a->grid_of,
                  "Frozen weights: evaluate only inside that detector's grid (ground truth "
                  "outside is ignored, detections outside dropped), as `compare` does");
  cmd->add_option("--limit", a->limit, "Evaluate only the first N frames (0: all)")
      ->capture_default_str();
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace mixsup::cli
