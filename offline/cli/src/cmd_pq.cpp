// mixsup pq: panoptic quality of a label set's clusters against the true instances of a
// simulated data set (thing classes, points in the camera's view by default).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/autolabel/lift.hpp"
#include "mixsup/eval/panoptic.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/label_set_file.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct PqArgs {
  std::string data;
  std::string labels;
  std::string json;
  bool all_points = false;
  int width = 1242;
  int height = 375;
};

void run_pq(const PqArgs& a) {
  const labels::LabelSet set = labels::read_label_set(a.labels);
  const std::vector<std::string> ids = kitti::list_frames(a.data);
  if (ids.size() != set.frames.size()) {
    throw std::invalid_argument(a.labels + " labels " + std::to_string(set.frames.size()) +
                                " frames, " + a.data + " holds " + std::to_string(ids.size()));
  }
  eval::PanopticReport report;
  Progress progress("pq", ids.size());
  for (std::size_t f = 0; f < ids.size(); ++f) {
    const io::Frame frame = kitti::read_frame(a.data, ids[f]);
    if (set.frames[f].frame_id != frame.id) {
      throw std::invalid_argument(a.labels + ": frame " + std::to_string(f) + " is '" +
                                  set.frames[f].frame_id + "', the data set's '" + frame.id + "'");
    }
    std::vector<std::uint8_t> scored(frame.points.size(), 1);
    if (!a.all_points) {
      if (!frame.calib) {
        throw std::invalid_argument("frame '" + frame.id + "' has no calib (use --all-points)");
      }
      scored = autolabel::in_image(frame.points, *frame.calib, a.width, a.height);
    }
    std::vector<eval::PanopticSegment> predicted;
    for (const labels::ClusterLabel& c : set.frames[f].clusters) {
      predicted.push_back({c.cls, c.point_ids});
    }
    eval::add_frame(report, predicted, eval::true_segments(frame), scored);
    progress.update(f + 1);
  }
  progress.finish();
  std::printf(
      "panoptic quality of %s on %s (%s; match IoU > %.1f, segments under %zu points "
      "neither FP nor FN)\n",
      a.labels.c_str(), a.data.c_str(), a.all_points ? "all points" : "points in the camera's view",
      eval::kPanopticMatchIou, eval::kPanopticMinPoints);
  std::printf("%-11s %6s %6s %6s %6s %6s %6s\n", "class", "TP", "FP", "FN", "SQ", "RQ", "PQ");
  nlohmann::ordered_json j;
  for (int k = 0; k < io::kNumObjectClasses; ++k) {
    const eval::PanopticCounts& c = report.classes[static_cast<std::size_t>(k)];
    const std::string name(io::name(static_cast<io::ObjectClass>(k)));
    std::printf("%-11s %6zu %6zu %6zu %6.1f %6.1f %6.1f\n", name.c_str(), c.tp, c.fp, c.fn,
                100.0 * c.sq(), 100.0 * c.rq(), 100.0 * c.pq());
    j["classes"][name] = {{"tp", c.tp},   {"fp", c.fp},   {"fn", c.fn},
                          {"sq", c.sq()}, {"rq", c.rq()}, {"pq", c.pq()}};
  }
  std::printf("%-11s %6s %6s %6s %6.1f %6.1f %6.1f\n", "mean", "", "", "", 100.0 * report.sq(),
              100.0 * report.rq(), 100.0 * report.pq());
  j["sq"] = report.sq();
  j["rq"] = report.rq();
  j["pq"] = report.pq();
  if (!a.json.empty()) {
    std::ofstream out(a.json);
    out << j.dump(2) << "\n";
    if (!out) {
      throw std::runtime_error(a.json + ": cannot write");
    }
  }
}

}  // namespace

void add_pq(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pq", "Panoptic quality (PQ, SQ, RQ) of a label set's clusters against the true instances");
  auto a = std::make_shared<PqArgs>();
  cmd->add_option("--data", a->data, "Data set folder with per-point truth (mixsup sim)")
      ->required();
  cmd->add_option("--labels", a->labels, "Label-set file (e.g. from mixsup autolabel)")->required();
  cmd->add_option("--json", a->json, "Also write the figures as JSON here");
  cmd->add_flag("--all-points", a->all_points,
                "Score every point, not only those in the camera's view");
  cmd->add_option("--image-width", a->width, "Camera image width (the view)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 15));
  cmd->add_option("--image-height", a->height, "Camera image height")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 15));
  cmd->callback([a] { run_pq(*a); });
}

}  // namespace mixsup::cli
