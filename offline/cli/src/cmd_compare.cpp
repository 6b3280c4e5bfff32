// mixsup compare: the label-efficiency table. Evaluates several runs' result folders on one
// validation set and prints, per run, 3D AP R40 (Moderate) and BEV AP per class, their mean,
// the share of the first run's mean, and the annotation cost of the run's label set, as the
// paper's tables do. Writes the table as Markdown and every number as JSON.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/eval/evaluate.hpp"
#include "mixsup/eval/heading.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/model/detector_file.hpp"

#include "commands.hpp"
#include "eval_region.hpp"

namespace mixsup::cli {
namespace {

struct CompareArgs {
  std::string data;
  std::string weights;  // its grid bounds the evaluation
  std::vector<std::string> runs;
  std::string markdown;
  std::string json;
  bool loose = false;
};

struct Run {
  std::string name;
  std::string results;
  std::string labels;
};

Run parse_run(const std::string& s) {
  const auto a = s.find('=');
  const auto b = s.find(':', a == std::string::npos ? 0 : a);
  if (a == std::string::npos || b == std::string::npos || a == 0) {
    throw std::invalid_argument("--run wants NAME=RESULTS_DIR:LABEL_SET.json, not '" + s + "'");
  }
  return {s.substr(0, a), s.substr(a + 1, b - a - 1), s.substr(b + 1)};
}

void run_compare(const CompareArgs& a) {
  if (a.runs.empty()) {
    throw std::invalid_argument("give at least one --run");
  }
  detectors::PillarGrid grid;
  if (!a.weights.empty()) {
    model::FrozenDetector model;
    if (const weights::Error e = model::load_frozen_detector(a.weights, model); !e.ok()) {
      throw std::runtime_error(e.message());
    }
    grid = model.config.grid;
  }
  const eval::GroundTruth gt = eval::load_ground_truth(a.data);
  eval::EvalConfig config = eval::EvalConfig::synthetic();
  if (a.loose) {
    config.iou = eval::loose_thresholds();
  }
  constexpr std::array<io::ObjectClass, 3> kClasses = {
      io::ObjectClass::car, io::ObjectClass::pedestrian, io::ObjectClass::cyclist};

  nlohmann::json out = nlohmann::json::array();
  char iou[160];
  std::snprintf(
      iou, sizeof iou,
      "AP R40 Moderate, IoU above Car %.2f, Pedestrian %.2f, Cyclist %.2f (3D and BEV)\n\n",
      config.iou.box3d[0], config.iou.box3d[1], config.iou.box3d[2]);
  std::string md =
      std::string(iou) +
      "| run | Car 3D | Ped 3D | Cyc 3D | mAP 3D | % of first | Car BEV | Ped BEV | Cyc BEV | "
      "mAP BEV | % of first | mAOS BEV | Car flips | cost "
      "|\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  double first_3d = 0.0;
  double first_bev = 0.0;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const Run run = parse_run(a.runs[i]);
    std::vector<std::vector<io::Object>> truth = gt.objects;
    eval::ResultFolder res = eval::read_result_folder(run.results, gt.ids, gt.calibs);
    restrict_to_grid(grid, truth, res.predictions);
    const eval::EvalResult r =
        eval::evaluate(std::span<const std::vector<io::Object>>(truth),
                       std::span<const std::vector<io::Object>>(res.predictions), config);
    std::vector<eval::FrameObjects> frames;
    for (std::size_t f = 0; f < truth.size(); ++f) {
      frames.push_back({truth[f], res.predictions[f]});
    }
    const auto flips = eval::heading_flips(frames, config);
    double aos_sum = 0.0;
    int aos_n = 0;
    for (io::ObjectClass c : kClasses) {
      const eval::Curve& curve = r.of(c).curve(eval::Metric::bev, io::Difficulty::moderate);
      if (curve.defined()) {
        aos_sum += curve.aos_r40;
        ++aos_n;
      }
    }
    const double maos = aos_n > 0 ? aos_sum / aos_n : 0.0;
    const labels::LabelSet set = labels::read_label_set(run.labels);
    const double cost = labels::annotation_cost(set);
    const auto ap = [&](io::ObjectClass c, eval::Metric m) {
      return r.of(c).curve(m, io::Difficulty::moderate).ap_r40;
    };
    const double map3d =
        r.mean_ap(eval::Metric::box3d, io::Difficulty::moderate, eval::Interpolation::r40)
            .value_or(0.0);
    const double mapbev =
        r.mean_ap(eval::Metric::bev, io::Difficulty::moderate, eval::Interpolation::r40)
            .value_or(0.0);
    if (i == 0) {
      first_3d = map3d;
      first_bev = mapbev;
    }
    const auto pct = [](double v, double ref) { return ref > 0.0 ? 100.0 * v / ref : 0.0; };
    char line[512];
    std::snprintf(line, sizeof line,
                  "| %s | %.2f | %.2f | %.2f | %.2f | %.1f %% | %.2f | %.2f | %.2f | %.2f | "
                  "%.1f %% | %.2f | %.1f %% | %.3f |\n",
                  run.name.c_str(), ap(kClasses[0], eval::Metric::box3d),
                  ap(kClasses[1], eval::Metric::box3d), ap(kClasses[2], eval::Metric::box3d), map3d,
                  pct(map3d, first_3d), ap(kClasses[0], eval::Metric::bev),
                  ap(kClasses[1], eval::Metric::bev), ap(kClasses[2], eval::Metric::bev), mapbev,
                  pct(mapbev, first_bev), maos, 100.0 * flips[0].dense_rate(), cost);
    md += line;
    nlohmann::json j = {{"run", run.name},
                        {"results", run.results},
                        {"labels", run.labels},
                        {"cost", cost},
                        {"box_labels", set.num_boxes()},
                        {"cluster_labels", set.num_clusters()},
                        {"map_3d_moderate_r40", map3d},
                        {"map_bev_moderate_r40", mapbev},
                        {"maos_bev_moderate_r40", maos}};
    for (io::ObjectClass c : kClasses) {
      const std::string n(io::name(c));
      j["ap_3d_moderate_r40"][n] = ap(c, eval::Metric::box3d);
      j["ap_bev_moderate_r40"][n] = ap(c, eval::Metric::bev);
      j["num_gt_moderate"][n] = r.of(c).curve(eval::Metric::box3d, io::Difficulty::moderate).num_gt;
      j["aos_bev_moderate_r40"][n] =
          r.of(c).curve(eval::Metric::bev, io::Difficulty::moderate).aos_r40;
      const eval::HeadingStats& h = flips[static_cast<std::size_t>(c)];
      j["heading_flips"][n] = {{"matched", h.matched},
                               {"flipped", h.flipped},
                               {"rate", h.rate()},
                               {"matched_20_points", h.matched_dense},
                               {"flipped_20_points", h.flipped_dense},
                               {"rate_20_points", h.dense_rate()}};
    }
    out.push_back(j);
  }
  std::fputs(md.c_str(), stdout);
  if (!a.markdown.empty()) {
    std::ofstream(a.markdown) << md;
  }
  if (!a.json.empty()) {
    std::ofstream(a.json) << out.dump(2) << '\n';
  }
}

}  // namespace

void add_compare(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare", "Label-efficiency table: several runs' detections on one validation set");
  auto a = std::make_shared<CompareArgs>();
  cmd->add_option("--data", a->data, "Validation data set (KITTI layout, synthetic)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--weights", a->weights,
                  "A run's weights: only ground truth inside its grid counts (the world is 360 "
                  "degrees, the detector sees its grid)");
  cmd->add_option("--run", a->runs, "NAME=RESULTS_DIR:LABEL_SET.json, the first is the reference")
      ->required();
  cmd->add_option("--markdown", a->markdown, "Write the table here");
  cmd->add_option("--json", a->json, "Write every number here");
  cmd->add_flag("--loose", a->loose,
                "Loose IoU thresholds (Car 0.5, Pedestrian 0.25, Cyclist 0.25) instead of 0.7 / "
                "0.5 / 0.5: detection without the box precision");
  cmd->callback([a] { run_compare(*a); });
}

}  // namespace mixsup::cli
