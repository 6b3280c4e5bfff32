// mixsup labels: a mixed-grained label set from a data set's ground truth (budget, noise,
// seed), with its annotation cost and the point mIoU of its clusters.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/label_set_file.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct LabelsArgs {
  std::string data;
  std::string out;
  std::string mode = "box_share";
  double share = 0.1;
  int noise = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> boost;
};

labels::ClusterNoise parse_noise(int n) {
  switch (n) {
    case 0:
      return labels::ClusterNoise::enlarge;
    case 1:
      return labels::ClusterNoise::shift_enlarge;
    case 2:
      return labels::ClusterNoise::shift_enlarge_rotate;
    case 3:
      return labels::ClusterNoise::clicks;
    default:
      throw std::invalid_argument("--noise must be 0, 1, 2 or 3 (three-click annotator)");
  }
}

// "Cyclist=0.3" -> boost[cyclist] = 0.3
void parse_boost(const std::string& s, labels::LabelConfig& config) {
  const auto eq = s.find('=');
  if (eq == std::string::npos) {
    throw std::invalid_argument("--boost wants CLASS=SHARE, e.g. Cyclist=0.3, not '" + s + "'");
  }
  const auto type = io::parse_object_type(s.substr(0, eq));
  const auto cls = type ? io::label_class(*type) : std::nullopt;
  if (!cls) {
    throw std::invalid_argument("--boost: '" + s.substr(0, eq) +
                                "' is not Car, Pedestrian or Cyclist");
  }
  std::size_t used = 0;
  const double share = std::stod(s.substr(eq + 1), &used);
  if (used != s.size() - eq - 1) {
    throw std::invalid_argument("--boost: bad share in '" + s + "'");
  }
  config.boost[static_cast<std::size_t>(*cls)] = share;
}

void run_labels(const LabelsArgs& a) {
  labels::LabelConfig config;
  const auto mode = labels::parse_budget_mode(a.mode);
  if (!mode) {
    throw std::invalid_argument(
        "--mode must be box_share, frame_share, all_boxes or "
        "all_clusters, not '" +
        a.mode + "'");
  }
  config.mode = *mode;
  config.share = a.share;
  config.noise = parse_noise(a.noise);
  config.seed = a.seed;
  for (const auto& b : a.boost) {
    parse_boost(b, config);
  }
  labels::validate(config);

  const std::vector<std::string> ids = kitti::list_frames(a.data);
  std::vector<io::Frame> frames;
  frames.reserve(ids.size());
  Progress progress("reading", ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    frames.push_back(kitti::read_frame(a.data, ids[i]));
    progress.update(i + 1);
  }
  progress.finish();

  const labels::LabelSet set = labels::make_label_set(frames, config, a.data);
  labels::write_label_set(a.out, set);
  const labels::NoiseReport noise = labels::noise_miou(frames, set);
  std::printf("label set  %s (%s, share %.4g, noise %d, seed %llu)\n", a.out.c_str(),
              a.mode.c_str(), a.share, a.noise, static_cast<unsigned long long>(a.seed));
  std::printf("frames     %zu\nobjects    %zu\nboxes      %zu\nclusters   %zu\n", frames.size(),
              set.num_objects(), set.num_boxes(), set.num_clusters());
  std::printf("cost       %.4f of full box labelling ((N_box + 0.14 N_cluster) / N_total)\n",
              labels::annotation_cost(set));
  if (noise.clusters > 0) {
    std::printf("cluster mIoU %.2f %% over %zu clusters (min %.2f %%, %zu dropped empty)",
                100.0 * noise.mean_iou, noise.clusters, 100.0 * noise.min_iou, noise.dropped);
    for (int c = 0; c < io::kNumObjectClasses; ++c) {
      const auto k = static_cast<std::size_t>(c);
      if (noise.class_clusters[k] > 0) {
        std::printf("; %s %.2f %%", std::string(io::name(static_cast<io::ObjectClass>(c))).c_str(),
                    100.0 * noise.class_mean_iou[k]);
      }
    }
    std::printf("\n");
  }
}

}  // namespace

void add_labels(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "labels", "Make a mixed-grained label set (boxes + clusters) from a data set's ground truth");
  auto a = std::make_shared<LabelsArgs>();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "Label-set JSON file to write")->required();
  cmd->add_option("--mode", a->mode,
                  "box_share (MixSup), frame_share (the 10 %-frames baseline), all_boxes, "
                  "all_clusters")
      ->capture_default_str();
  cmd->add_option("--share", a->share, "Share of objects (box_share) or frames (frame_share)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--noise", a->noise,
                  "Cluster noise: 0 enlarge U[1, 1.1); 1 shift 0.1 m + enlarge 0-50 %; 2 shift "
                  "0.2 m + enlarge 0-20 % + rotate 15 deg; 3 simulated three-click annotator")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of every random choice")->capture_default_str();
  cmd->add_option("--boost", a->boost, "Higher box share for a class, e.g. Cyclist=0.3");
  cmd->callback([a] { run_labels(*a); });
}

}  // namespace mixsup::cli
