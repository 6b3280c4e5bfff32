// mixsup stats DIR: what a data set holds, so a user can check it before training on it.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/sim/intensity_census.hpp"

#include "commands.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct Summary {
  std::size_t count = 0;
  double sum = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::vector<double> values;

  void add(double v) {
    min = count == 0 ? v : std::min(min, v);
    max = count == 0 ? v : std::max(max, v);
    sum += v;
    ++count;
    values.push_back(v);
  }
  [[nodiscard]] double mean() const { return count > 0 ? sum / static_cast<double>(count) : 0.0; }
  [[nodiscard]] double median() {
    if (values.empty()) {
      return 0.0;
    }
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
  }
};

void print_intensity(const sim::IntensityCensus& census) {
  std::printf(
      "\nIntensity in the camera's view (x > 0, |y| < 0.8 x), ground by 2 m cells "
      "(offline/sim/README.md, \"Appearance\"):\n\n"
      "| group | points | zeros | p10 | p25 | median | p75 | p90 | mean | hundredths |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (std::size_t g = 0; g < sim::kIntensityGroups; ++g) {
    const auto group = static_cast<sim::IntensityGroup>(g);
    const sim::IntensitySummary s = census.summary(group);
    const std::string name(sim::intensity_group_name(group));
    std::printf("| %s | %zu | %.1f %% | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %s |\n",
                name.c_str(), s.count, 100.0 * s.zero_share, s.quantile[0], s.quantile[1],
                s.quantile[2], s.quantile[3], s.quantile[4], s.mean, s.hundredths ? "yes" : "no");
  }
}

void run_stats(const std::filesystem::path& dir, std::size_t limit, bool intensity) {
  std::vector<std::string> ids = kitti::list_frames(dir);
  if (limit > 0 && ids.size() > limit) {
    ids.resize(limit);
  }
  Summary points;
  // Per object type and difficulty; per type the points per object.
  std::map<std::string, std::array<std::size_t, 4>> by_difficulty;
  std::map<std::string, Summary> points_per_object;
  bool point_labels = false;
  sim::IntensityCensus census;
  Progress progress("stats", ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const io::Frame f = kitti::read_frame(dir, ids[i]);
    point_labels = point_labels || f.has_point_labels();
    if (intensity) {
      census.add(f);
    }
    points.add(static_cast<double>(f.points.size()));
    for (const io::Object& o : f.objects) {
      const std::string type(io::kitti_name(o.type));
      by_difficulty[type][static_cast<std::size_t>(o.difficulty)] += 1;
      if (o.type != io::ObjectType::dont_care) {
        points_per_object[type].add(o.num_points);
      }
    }
    progress.update(i + 1);
  }
  progress.finish();

  std::printf("data set   %s\n", dir.c_str());
  std::printf("frames     %zu%s\n", ids.size(), point_labels ? " (with point labels)" : "");
  std::printf("points     mean %.0f, median %.0f, min %.0f, max %.0f per frame\n\n", points.mean(),
              points.median(), points.min, points.max);
  std::printf(
      "| type | objects | Easy | Moderate | Hard | Unknown | points/object mean | median "
      "| min | max |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (auto& [type, counts] : by_difficulty) {
    const std::size_t total = counts[0] + counts[1] + counts[2] + counts[3];
    Summary& pts = points_per_object[type];
    if (type == "DontCare") {
      std::printf("| %s | %zu | | | | | | | | |\n", type.c_str(), total);
      continue;
    }
    std::printf("| %s | %zu | %zu | %zu | %zu | %zu | %.1f | %.0f | %.0f | %.0f |\n", type.c_str(),
                total, counts[0], counts[1], counts[2], counts[3], pts.mean(), pts.median(),
                pts.min, pts.max);
  }
  std::printf(
      "\nDifficulty counts are exclusive (an Easy object is not also counted as Moderate).\n");
  if (intensity) {
    print_intensity(census);
  }
}

// The measured cost of a label set drawn by hand (`mixsup annotate` records each label's
// seconds): seconds per cluster and per box, their ratio beside the paper's, and the set's cost.
void run_label_stats(const std::filesystem::path& file) {
  const labels::LabelSet set = labels::read_label_set(file);
  Summary box_s;
  Summary cluster_s;
  std::size_t boxes = 0;
  std::size_t clusters = 0;
  for (const auto& f : set.frames) {
    for (const auto& b : f.boxes) {
      if (b.is_pseudo()) {
        ++clusters;  // paid for as a cluster (labels/README.md, "Pseudo boxes")
        continue;
      }
      ++boxes;
      if (b.seconds) {
        box_s.add(*b.seconds);
      }
    }
    for (const auto& c : f.clusters) {
      ++clusters;
      if (c.seconds) {
        cluster_s.add(*c.seconds);
      }
    }
  }
  std::printf("label set  %s (data set %s)\n", file.c_str(), set.dataset.c_str());
  std::printf("labels     %zu boxes, %zu clusters, %zu labellable objects\n\n", boxes, clusters,
              set.num_objects());
  std::printf(
      "| label | with seconds | mean s | median s | min s | max s | total s |\n"
      "|---|---:|---:|---:|---:|---:|---:|\n");
  const auto row = [](const char* name, Summary& s) {
    std::printf("| %s | %zu | %.2f | %.2f | %.2f | %.2f | %.1f |\n", name, s.count, s.mean(),
                s.median(), s.min, s.max, s.sum);
  };
  row("box", box_s);
  row("cluster", cluster_s);
  const double paper = labels::kClusterCost;
  if (box_s.count > 0 && cluster_s.count > 0 && box_s.mean() > 0.0) {
    const double ratio = cluster_s.mean() / box_s.mean();
    std::printf(
        "\nseconds per cluster / seconds per box: %.3f measured (means), %.2f in the paper\n",
        ratio, paper);
    std::printf(
        "cost in box units: %.2f measured (boxes + %.3f x clusters), %.2f by the paper's "
        "%.2f\n",
        static_cast<double>(boxes) + ratio * static_cast<double>(clusters), ratio,
        static_cast<double>(boxes) + paper * static_cast<double>(clusters), paper);
  } else {
    std::printf(
        "\nno measured ratio: it needs timed boxes and timed clusters (mixsup annotate "
        "records them); the paper's is %.2f\n",
        paper);
    std::printf("cost in box units: %.2f by the paper's %.2f\n",
                static_cast<double>(boxes) + paper * static_cast<double>(clusters), paper);
  }
  std::printf("cost in seconds: %.1f recorded over %zu of %zu labels\n", box_s.sum + cluster_s.sum,
              box_s.count + cluster_s.count, boxes + clusters);
  std::printf("annotation cost (box units per labellable object, labels/README.md): %.3f\n",
              labels::annotation_cost(set));
}

}  // namespace

void add_stats(CLI::App& app) {
  auto* cmd = app.add_subcommand("stats",
                                 "Frames, points per frame, objects per class and "
                                 "difficulty, points per object of a data set");
  auto dir = std::make_shared<std::string>();
  auto limit = std::make_shared<std::size_t>(0);
  auto intensity = std::make_shared<bool>(false);
  auto label_file = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "Data set folder (KITTI layout: velodyne/, label_2/, calib/)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labels", *label_file,
                  "A label-set file instead: seconds per box and per cluster (as mixsup "
                  "annotate records them), their ratio beside the paper's 0.14, the set's cost")
      ->check(CLI::ExistingFile);
  cmd->add_option("--limit", *limit, "Read only the first N frames (0: all)");
  cmd->add_flag("--intensity", *intensity,
                "Also the intensity's distribution per group (ground near and far, car, "
                "pedestrian, cyclist, other), measured alike on real and simulated frames");
  cmd->callback([cmd, dir, limit, intensity, label_file] {
    if (!label_file->empty()) {
      run_label_stats(*label_file);
    }
    if (!dir->empty()) {
      run_stats(*dir, *limit, *intensity);
    } else if (label_file->empty()) {
      throw CLI::RequiredError(cmd->get_name() + ": a data set folder or --labels");
    }
  });
}

}  // namespace mixsup::cli
