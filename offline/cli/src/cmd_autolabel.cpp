// mixsup autolabel: a label set from image masks made elsewhere (or by `mixsup sim --masks`):
// lift each frame's masks to its points through the calibration, refine them with SAR, and
// write the label set, optionally beside the human boxes `mixsup labels` would choose.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/autolabel/auto_labels.hpp"
#include "mixsup/autolabel/masks.hpp"
#include "mixsup/autolabel/sar.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/label_set_file.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct AutolabelArgs {
  std::string data;
  std::string masks;
  std::string out;
  double share = 0.0;
  std::uint64_t seed = 0;
  std::string clean_up = "none";
  bool no_sar = false;
  int width = 0;  // 0: image_2's PNG size, else KITTI's 1242 x 375
  int height = 0;
  autolabel::SarConfig sar;
};

void run_autolabel(const AutolabelArgs& a) {
  const auto clean_up = autolabel::parse_clean_up(a.clean_up);
  if (!clean_up) {
    throw std::invalid_argument("--clean-up must be none, false-positives or misses, not '" +
                                a.clean_up + "'");
  }
  const std::vector<std::string> ids = kitti::list_frames(a.data);
  std::vector<io::Frame> frames;
  std::vector<autolabel::Segments> segments;
  frames.reserve(ids.size());
  segments.reserve(ids.size());
  autolabel::SarScratch scratch;
  Progress progress(a.no_sar ? "lifting masks" : "lifting masks + SAR", ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    frames.push_back(kitti::read_frame(a.data, ids[i]));
    const io::Frame& frame = frames.back();
    if (*clean_up != autolabel::CleanUp::none && !frame.has_point_labels()) {
      throw std::invalid_argument("--clean-up " + a.clean_up +
                                  ": the clean-up needs per-point truth, which frame '" + frame.id +
                                  "' has not (simulated data has)");
    }
    if (!frame.calib) {
      throw std::invalid_argument("frame '" + frame.id + "' of " + a.data +
                                  " has no calib: masks cannot be lifted without one");
    }
    int w = a.width;
    int h = a.height;
    if (w == 0) {
      const auto size =
          autolabel::png_size(std::filesystem::path(a.data) / "image_2" / (frame.id + ".png"));
      w = size ? size->first : 1242;
      h = size ? size->second : 375;
    }
    const autolabel::MaskImage masks = autolabel::read_masks(a.masks, frame.id, w, h);
    const autolabel::PointMasks lifted = autolabel::lift_masks(frame.points, *frame.calib, masks);
    segments.push_back(a.no_sar ? autolabel::segments_of(lifted)
                                : autolabel::refine(frame.points, lifted, a.sar, scratch));
    progress.update(i + 1);
  }
  progress.finish();
  autolabel::AutoLabelConfig config;
  config.box_share = a.share;
  config.seed = a.seed;
  config.clean_up = *clean_up;
  const labels::LabelSet set = autolabel::make_auto_label_set(frames, segments, config, a.data);
  labels::write_label_set(a.out, set);
  std::size_t auto_clusters = 0;
  for (const auto& f : set.frames) {
    for (const auto& c : f.clusters) {
      auto_clusters += c.object == labels::kNoObject ? 1 : 0;
    }
  }
  std::printf("label set  %s (%s, box share %.4g, seed %llu, clean-up %s)\n", a.out.c_str(),
              a.no_sar ? "lifted masks without SAR" : "lifted masks + SAR", a.share,
              static_cast<unsigned long long>(a.seed), a.clean_up.c_str());
  std::printf(
      "frames     %zu\nobjects    %zu\nboxes      %zu\nclusters   %zu (automatic %zu, human %zu)\n"
      "cost       %.4f of all boxes (a cluster at %.3g of a box)\n",
      frames.size(), set.num_objects(), set.num_boxes(), set.num_clusters(), auto_clusters,
      set.num_clusters() - auto_clusters, labels::annotation_cost(set), set.cluster_cost);
}

}  // namespace

void add_autolabel(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "autolabel",
      "Cluster labels from image masks: lift them to the points, refine them with SAR, write a "
      "label set (offline/autolabel/README.md has the mask formats)");
  auto a = std::make_shared<AutolabelArgs>();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout, with calib)")->required();
  cmd->add_option("--masks", a->masks,
                  "Mask folder: <frame>_instance.png + <frame>_class.png, or <frame>.json")
      ->required();
  cmd->add_option("--out", a->out, "Label-set file to write")->required();
  cmd->add_option("--share", a->share,
                  "Box share as `mixsup labels --mode box_share --share` chooses it (same "
                  "--seed, same boxes); 0: no boxes")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", a->seed, "Seed of the box budget")->capture_default_str();
  cmd->add_option("--clean-up", a->clean_up,
                  "Simulated human clean-up (needs per-point truth): none (run e), "
                  "false-positives (run e'), misses (run e'': also adds the missed objects)")
      ->capture_default_str();
  cmd->add_flag("--no-sar", a->no_sar, "Keep the lifted masks as they are (no refinement)");
  cmd->add_option("--image-width", a->width,
                  "Mask width in pixels (default: image_2/<frame>.png's, else 1242)")
      ->check(CLI::Range(1, 1 << 15));
  cmd->add_option("--image-height", a->height, "Mask height in pixels (default as the width)")
      ->check(CLI::Range(1, 1 << 15));
  cmd->add_option("--range-factor", a->sar.range_factor, "SAR: link distance per metre of range")
      ->capture_default_str()
      ->check(CLI::Range(0.0F, 0.5F));
  cmd->add_option("--tau-vehicle", a->sar.tau_vehicle, "SAR: least link distance of vehicles (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.05F, 5.0F));
  cmd->add_option("--tau-other", a->sar.tau_other, "SAR: least link distance of other classes (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.05F, 5.0F));
  cmd->callback([a] {
    if ((a->width == 0) != (a->height == 0)) {
      throw std::invalid_argument("--image-width and --image-height go together");
    }
    run_autolabel(*a);
  });
}

}  // namespace mixsup::cli
