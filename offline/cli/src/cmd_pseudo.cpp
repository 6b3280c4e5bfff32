// mixsup pseudo: self-training's label step (docs/method.md section 6). A detector trained on a
// mixed-grained label set has detected on the training frames (mixsup detect); where a
// confident prediction matches a cluster label of its class, the cluster becomes a pseudo box.
// The new label set trains the next detector. Where the data set has true boxes (synthetic
// data, or KITTI's own labels), the pseudo boxes are scored against them.

#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mixsup/eval/config.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/labels/pseudo_boxes.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct PseudoArgs {
  std::string data;
  std::string labels;
  std::string results;
  std::string out;
  labels::PseudoBoxConfig config;
};

void print_quality(const std::vector<io::Frame>& frames, const labels::LabelSet& set) {
  const eval::IouThresholds strict = eval::strict_thresholds();
  std::array<std::size_t, io::kNumObjectClasses> count{};
  std::array<std::size_t, io::kNumObjectClasses> good{};
  std::array<double, io::kNumObjectClasses> iou3d{};
  std::array<double, io::kNumObjectClasses> ioubev{};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (const labels::BoxLabel& b : set.frames[f].boxes) {
      if (!b.is_pseudo()) {
        continue;
      }
      const geometry::Box& truth = frames[f].objects[b.object].box;
      const auto k = static_cast<std::size_t>(b.cls);
      const float v = geometry::iou_3d(b.box, truth);
      ++count[k];
      iou3d[k] += v;
      ioubev[k] += geometry::iou_bev(b.box, truth);
      good[k] += static_cast<double>(v) >= strict.box3d[k] ? 1U : 0U;
    }
  }
  std::printf("pseudo boxes against the true boxes of their objects:\n");
  std::printf("  %-10s %6s %10s %11s %14s\n", "class", "boxes", "mean 3D IoU", "mean BEV IoU",
              "3D IoU >= strict");
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (count[k] == 0) {
      continue;
    }
    const auto n = static_cast<double>(count[k]);
    std::printf("  %-10s %6zu %10.3f %11.3f %13.1f %%\n",
                std::string(io::name(static_cast<io::ObjectClass>(c))).c_str(), count[k],
                iou3d[k] / n, ioubev[k] / n, 100.0 * static_cast<double>(good[k]) / n);
  }
}

void run_pseudo(const PseudoArgs& a) {
  labels::validate(a.config);
  const labels::LabelSet set = labels::read_label_set(a.labels);
  const std::vector<std::string> ids = kitti::list_frames(a.data);
  std::vector<io::Frame> frames;
  frames.reserve(ids.size());
  std::vector<std::optional<io::Calib>> calibs;
  calibs.reserve(ids.size());
  Progress progress("reading", ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    frames.push_back(kitti::read_frame(a.data, ids[i]));
    calibs.push_back(frames.back().calib);
    progress.update(i + 1);
  }
  progress.finish();
  const eval::ResultFolder results = eval::read_result_folder(a.results, ids, calibs);
  if (results.missing_files > 0) {
    std::fprintf(stderr, "pseudo: %zu of %zu frames have no result file (read as no detections)\n",
                 results.missing_files, ids.size());
  }

  labels::PseudoBoxReport report;
  const labels::LabelSet out =
      labels::with_pseudo_boxes(set, frames, results.predictions, a.config, &report);
  labels::write_label_set(a.out, out);

  std::printf("label set  %s (from %s; predictions %s; score >= %.2f, point share >= %.2f)\n",
              a.out.c_str(), a.labels.c_str(), a.results.c_str(), a.config.min_score,
              a.config.min_point_share);
  std::printf("confident predictions %zu, matching no cluster %zu\n", report.confident,
              report.unmatched);
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (report.clusters[k] > 0) {
      std::printf("  %-10s %6zu of %6zu clusters became pseudo boxes (%.1f %%)\n",
                  std::string(io::name(static_cast<io::ObjectClass>(c))).c_str(),
                  report.replaced[k], report.clusters[k],
                  100.0 * static_cast<double>(report.replaced[k]) /
                      static_cast<double>(report.clusters[k]));
    }
  }
  std::printf("boxes      %zu (%zu human, %zu pseudo)\nclusters   %zu\n", out.num_boxes(),
              out.num_boxes() - out.num_pseudo_boxes(), out.num_pseudo_boxes(), out.num_clusters());
  std::printf("cost       %.4f of full box labelling (a pseudo box costs its cluster)\n",
              labels::annotation_cost(out));
  print_quality(frames, out);
}

}  // namespace

void add_pseudo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pseudo",
      "Self-training: turn cluster labels matched by confident predictions into pseudo boxes");
  auto a = std::make_shared<PseudoArgs>();
  cmd->add_option("--data", a->data, "Training data set folder (KITTI layout) of the labels")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labels", a->labels, "Label-set JSON file the detector was trained on")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--results", a->results,
                  "KITTI result files of that detector on the same frames (mixsup detect)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "Label-set JSON file to write")->required();
  cmd->add_option("--min-score", a->config.min_score, "Least score of a prediction that is used")
      ->capture_default_str();
  cmd->add_option("--min-point-share", a->config.min_point_share,
                  "Least share of a cluster's points inside the predicted box (BEV) to match")
      ->capture_default_str();
  cmd->callback([a] { run_pseudo(*a); });
}

}  // namespace mixsup::cli
