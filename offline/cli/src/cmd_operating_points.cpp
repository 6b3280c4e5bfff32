// mixsup operating-points: recall, precision and false positives per frame of a folder of
// KITTI result files at fixed score thresholds, in the camera's view and the detector's grid.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/eval/operating_points.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/kitti/image.hpp"
#include "mixsup/model/detector_file.hpp"

#include "commands.hpp"
#include "eval_region.hpp"

namespace mixsup::cli {
namespace {

struct OperatingArgs {
  std::string data;
  std::string results;
  std::string grid_of;
  std::string scores = "0.3,0.5";
  float iou = 0.5F;
  bool camera_view = true;
  std::string json;
  std::size_t limit = 0;
};

std::vector<float> parse_scores(const std::string& text) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    float v = 0.0F;
    try {
      v = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw std::invalid_argument("--scores: '" + item + "' is not a number");
    }
    out.push_back(v);
  }
  return out;
}

// KITTI labels only what camera 2 sees: ground truth out of its view becomes unknown (ignored)
// and detections out of it are dropped. Frames without a calib are left as they are.
void restrict_to_camera_view(const eval::GroundTruth& gt,
                             std::vector<std::vector<io::Object>>& truth,
                             std::vector<std::vector<io::Object>>& predictions) {
  for (std::size_t f = 0; f < truth.size(); ++f) {
    if (!gt.calibs[f]) {
      continue;
    }
    const io::Calib& calib = *gt.calibs[f];
    for (io::Object& o : truth[f]) {
      if (o.type != io::ObjectType::dont_care && !kitti::project_box(o.box, calib).visible) {
        o.difficulty = io::Difficulty::unknown;
      }
    }
    std::erase_if(predictions[f],
                  [&](const io::Object& o) { return !kitti::project_box(o.box, calib).visible; });
  }
}

void write_json(const std::string& path, const eval::OperatingPoints& p) {
  nlohmann::json j;
  j["frames"] = p.frames;
  j["iou_bev"] = p.config.iou_bev;
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const std::string name(io::name(static_cast<io::ObjectClass>(c)));
    for (std::size_t k = 0; k < p.config.scores.size(); ++k) {
      const eval::ClassAtScore& a = p.at[static_cast<std::size_t>(c)][k];
      j["classes"][name].push_back({{"score", p.config.scores[k]},
                                    {"objects", a.ground_truth},
                                    {"tp", a.true_positives},
                                    {"fp", a.false_positives},
                                    {"ignored", a.ignored},
                                    {"recall", a.recall()},
                                    {"precision", a.precision()}});
    }
  }
  for (std::size_t k = 0; k < p.config.scores.size(); ++k) {
    j["false_positives_per_frame"].push_back(
        {{"score", p.config.scores[k]}, {"value", p.false_positives_per_frame(k)}});
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) {
    throw std::runtime_error("--json " + path + ": cannot be written");
  }
}

void run_operating_points(const OperatingArgs& a) {
  eval::OperatingPointConfig cfg;
  cfg.scores = parse_scores(a.scores);
  cfg.iou_bev = a.iou;
  eval::GroundTruth gt = eval::load_ground_truth(a.data, a.limit);
  eval::ResultFolder res = eval::read_result_folder(a.results, gt.ids, gt.calibs);
  if (a.camera_view) {
    restrict_to_camera_view(gt, gt.objects, res.predictions);
  }
  if (!a.grid_of.empty()) {
    model::FrozenDetector model;
    if (const weights::Error e = model::load_frozen_detector(a.grid_of, model); !e.ok()) {
      throw std::runtime_error("--grid-of: " + e.message());
    }
    restrict_to_grid(model.config.grid, gt.objects, res.predictions);
  }
  std::vector<eval::FrameObjects> frames;
  for (std::size_t f = 0; f < gt.objects.size(); ++f) {
    frames.push_back({gt.objects[f], res.predictions[f]});
  }
  const eval::OperatingPoints p = eval::operating_points(frames, cfg);
  std::printf("region: %s%s\n", a.camera_view ? "camera 2's view" : "everywhere",
              a.grid_of.empty() ? "" : ", inside the detector's grid");
  std::fputs(eval::format_operating_points(p).c_str(), stdout);
  if (!a.json.empty()) {
    write_json(a.json, p);
    std::printf("JSON: %s\n", a.json.c_str());
  }
}

}  // namespace

void add_operating_points(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "operating-points",
      "Recall, precision and false positives per frame at fixed score thresholds (BEV IoU)");
  auto a = std::make_shared<OperatingArgs>();
  cmd->add_option("--data", a->data, "Data set folder with the ground truth (KITTI layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Folder of KITTI result files (mixsup detect)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--scores", a->scores, "Comma-separated score thresholds")->capture_default_str();
  cmd->add_option("--iou", a->iou, "BEV IoU a match needs")
      ->check(CLI::Range(0.01F, 1.0F))
      ->capture_default_str();
  cmd->add_option("--grid-of", a->grid_of,
                  "Frozen weights: only inside that detector's grid (ground truth outside is "
                  "ignored, detections outside dropped)");
  cmd->add_option("--camera-view", a->camera_view,
                  "Only what camera 2 sees (KITTI labels nothing else); needs the calib")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Also write the figures as JSON");
  cmd->add_option("--limit", a->limit, "Only the first N frames (0: all)");
  cmd->callback([a] { run_operating_points(*a); });
}

}  // namespace mixsup::cli
