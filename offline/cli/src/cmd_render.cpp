// mixsup render: a bird's-eye-view PNG of one frame, with its ground truth or a label set's
// boxes and clusters drawn over the points.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/label.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/render/bev.hpp"

#include "commands.hpp"

namespace mixsup::cli {
namespace {

struct RenderArgs {
  std::string data;
  std::string frame;
  std::string out;
  std::string colour = "class";
  std::string labels;
  std::string predictions;
  float range = 60.0F;
  bool ahead_only = false;
  bool instance_colours = false;
  float ppm = 10.0F;
  std::string grid_of;
  bool no_legend = false;
};

render::Colouring parse_colouring(const std::string& s) {
  if (s == "class") {
    return render::Colouring::by_class;
  }
  if (s == "intensity") {
    return render::Colouring::by_intensity;
  }
  if (s == "height") {
    return render::Colouring::by_height;
  }
  throw std::invalid_argument("--colour must be class, intensity or height, not '" + s + "'");
}

void run_render(const RenderArgs& a) {
  const io::Frame frame = kitti::read_frame(a.data, a.frame);
  render::BevView view;
  view.x_min = a.ahead_only ? 0.0F : -a.range;
  view.x_max = a.range;
  view.y_min = -a.range;
  view.y_max = a.range;
  view.pixels_per_metre = a.ppm;
  view.legend = !a.no_legend;
  view.scale_bar = !a.no_legend;

  std::vector<io::Object> boxes;
  std::vector<render::ClusterOverlay> clusters;
  labels::LabelSet set;
  render::Overlays overlays;
  if (a.labels.empty()) {
    overlays.ground_truth = frame.objects;
  } else {
    set = labels::read_label_set(a.labels);
    const labels::FrameLabels* fl = nullptr;
    for (const auto& f : set.frames) {
      fl = f.frame_id == frame.id ? &f : fl;
    }
    if (fl == nullptr) {
      throw std::invalid_argument("label set " + a.labels + " has no frame " + frame.id);
    }
    for (const auto& b : fl->boxes) {
      io::Object o;
      o.type = io::object_type(b.cls);
      o.box = b.box;
      boxes.push_back(o);
    }
    for (const auto& c : fl->clusters) {
      clusters.push_back({c.cls, c.point_ids});
      if (a.instance_colours) {
        // A fixed, well spread hue per cluster index, so neighbouring instances tell apart.
        const double h = std::fmod(0.618033988749895 * static_cast<double>(clusters.size()), 1.0);
        const auto channel = [h](double shift) {
          const double x = std::abs(std::fmod(h * 6.0 + shift, 6.0) - 3.0) - 1.0;
          return static_cast<std::uint8_t>(80.0 + 175.0 * std::clamp(x, 0.0, 1.0));
        };
        clusters.back().colour = render::Rgb{channel(0.0), channel(4.0), channel(2.0)};
      }
    }
    overlays.ground_truth = boxes;
    overlays.clusters = clusters;
    view.truth_name = "box labels";
  }
  std::vector<io::Object> predicted;
  if (!a.predictions.empty()) {
    const std::filesystem::path file = std::filesystem::path(a.predictions) / (frame.id + ".txt");
    if (!std::filesystem::exists(file)) {
      throw std::invalid_argument("no result file " + file.string());
    }
    predicted = kitti::read_label_file(file, frame.calib.value_or(io::Calib{}));
    overlays.predictions = predicted;
  }
  if (!a.grid_of.empty()) {
    model::FrozenDetector model;
    if (const weights::Error e = model::load_frozen_detector(a.grid_of, model); !e.ok()) {
      throw std::runtime_error("--grid-of: " + e.message());
    }
    const detectors::PillarGrid& g = model.config.grid;
    overlays.detector_grid = render::Region{g.x_min, g.x_max, g.y_min, g.y_max};
  }
  const render::Colouring colouring = parse_colouring(a.colour);
  if (colouring == render::Colouring::by_class && !frame.has_point_labels()) {
    std::fprintf(stderr, "mixsup render: frame %s has no point labels; colouring by intensity\n",
                 frame.id.c_str());
  }
  const render::Image img = render::render_bev(frame, view, colouring, overlays);
  render::write_png(a.out, img);
  std::printf("wrote %s (%d x %d px, %zu points, %zu boxes, %zu clusters, %zu predictions)\n",
              a.out.c_str(), img.width, img.height, frame.points.size(),
              a.labels.empty() ? frame.objects.size() : boxes.size(), clusters.size(),
              predicted.size());
}

}  // namespace

void add_render(CLI::App& app) {
  auto* cmd = app.add_subcommand("render",
                                 "Bird's-eye-view PNG of one frame: points coloured "
                                 "by class or intensity, boxes, clusters");
  auto a = std::make_shared<RenderArgs>();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--frame", a->frame, "Frame id, e.g. 000000")->required();
  cmd->add_option("--out", a->out, "PNG file to write")->required();
  cmd->add_option("--colour", a->colour, "Point colours: class, intensity or height")
      ->capture_default_str();
  cmd->add_option("--labels", a->labels,
                  "Label set (JSON from `mixsup labels`): draw its boxes and clusters instead of "
                  "the ground truth")
      ->check(CLI::ExistingFile);
  cmd->add_option("--predictions", a->predictions,
                  "Folder of KITTI result files (mixsup detect): draws this frame's detections "
                  "in their class's colour");
  cmd->add_option("--range", a->range, "Half width of the view in metres")
      ->capture_default_str()
      ->check(CLI::Range(1.0F, 200.0F));
  cmd->add_flag("--instance-colours", a->instance_colours,
                "Draw each cluster of --labels in a colour of its own (to tell instances apart)");
  cmd->add_flag("--ahead", a->ahead_only, "Show only x >= 0 (KITTI's labelled camera view)");
  cmd->add_option("--ppm", a->ppm, "Pixels per metre")
      ->capture_default_str()
      ->check(CLI::Range(0.5F, 50.0F));
  cmd->add_option("--grid-of", a->grid_of,
                  "Frozen weights file: outline the region its detector sees")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-legend", a->no_legend, "Leave out the legend and the scale bar");
  cmd->callback([a] { run_render(*a); });
}

}  // namespace mixsup::cli
