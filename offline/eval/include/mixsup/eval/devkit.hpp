#pragma once
// KITTI's official object evaluation (devkit_object's evaluate_object.cpp, the 41-recall-point
// version) restated rule for rule on the rows it reads from label files, in double and in the
// camera frame, so `mixsup eval --protocol kitti` gives the devkit's numbers:
//   - rows are read as its fscanf loop reads them (ground truth: 15 fields, detections: 16; a
//     detection line without a score is skipped; type names compare case-insensitively);
//   - 2-D overlap from the image boxes, BEV overlap from the rotated (x, z) rectangles in the
//     camera frame, 3-D overlap from that and the camera-y extent [y - h, y];
//   - ground truth difficulty from height (<= 40 / 25 / 25 px ignores), occlusion and
//     truncation; a detection lower than the level's height (its height truncated to an
//     integer) is ignored whatever its class;
//   - DontCare regions tested with the metric's own overlap against the DontCare row's box
//     (criterion "share of the detection"): in BEV and 3-D the placeholder box of a DontCare
//     row never overlaps, so there the rule only fires for rows with a real box;
//   - AOS on the 2-D metric, unless any detection has alpha = -10;
//   - a metric is evaluated for a class only when some detection of that class provides it.
// README.md lists what differs from the program on purpose (each behind an option, off by
// default).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/eval/average_precision.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::eval::devkit {

// One label or result row, the devkit's tGroundtruth / tDetection.
struct Row {
  std::string type;
  double truncation = -1.0;
  std::int32_t occlusion = -1;
  double alpha = -10.0;
  double x1 = -1.0, y1 = -1.0, x2 = -1.0, y2 = -1.0;  // 2-D box, pixels
  double h = 0.0, w = 0.0, l = 0.0;                   // size, metres
  double t1 = 0.0, t2 = 0.0, t3 = 0.0;                // bottom centre, camera frame
  double ry = 0.0;                                    // yaw about camera y
  double score = -1000.0;                             // detections only
};

// The rows of a file's text, as the devkit's loop of fscanf calls reads them (whitespace of
// any kind separates fields; a record that fails part-way is dropped and reading goes on from
// where the failing field stood).
[[nodiscard]] std::vector<Row> parse_ground_truth(std::string_view text);
[[nodiscard]] std::vector<Row> parse_detections(std::string_view text);
// Throws std::runtime_error naming the path when it cannot be read or is a directory.
[[nodiscard]] std::string read_text(const std::filesystem::path& file);

enum class Metric : std::uint8_t { image = 0, ground = 1, box3d = 2 };  // the devkit's METRIC
inline constexpr int kNumMetrics = 3;
[[nodiscard]] std::string_view name(Metric metric) noexcept;  // "2D", "BEV", "3D"

struct Options {
  // MIN_OVERLAP[metric][class]: 0.7 / 0.5 / 0.5 for each metric.
  std::array<std::array<double, io::kNumObjectClasses>, kNumMetrics> min_overlap{
      {{0.7, 0.5, 0.5}, {0.7, 0.5, 0.5}, {0.7, 0.5, 0.5}}};
  // Deliberate difference: in BEV and 3-D, test DontCare regions with their 2-D boxes (the
  // image criterion) instead of the placeholder 3-D box. Off: the devkit.
  bool dont_care_2d_in_3d = false;

  // Car 0.5, Pedestrian 0.25, Cyclist 0.25 for BEV and 3-D (papers' "loose" set); 2-D keeps
  // the devkit's 0.7 / 0.5 / 0.5.
  [[nodiscard]] static Options loose() noexcept;
};

struct LevelResult {
  std::size_t num_gt = 0;          // valid ground truth (n_gt)
  std::vector<double> thresholds;  // getThresholds, descending, at most 41
  PrecisionSamples precision{};    // the devkit's stats_*.txt line
  PrecisionSamples aos{};          // orientation similarity (2-D metric with AOS only)
  double ap_r40 = 0.0, ap_r11 = 0.0;
  double aos_r40 = 0.0, aos_r11 = 0.0;
};

struct MetricResult {
  bool evaluated = false;  // the devkit writes no stats file for this class and metric
  bool has_aos = false;
  std::array<LevelResult, 3> levels;  // easy, moderate, hard
};

struct ClassResult {
  io::ObjectClass cls = io::ObjectClass::car;
  std::array<MetricResult, kNumMetrics> metrics;
  [[nodiscard]] const MetricResult& of(Metric metric) const noexcept {
    return metrics[static_cast<std::size_t>(metric)];
  }
};

struct FrameRows {
  std::string id;
  std::vector<Row> ground_truth;
  std::vector<Row> detections;
};

struct Result {
  Options options;
  std::size_t num_frames = 0;
  std::size_t num_detections = 0;
  bool compute_aos = false;          // false when a detection has alpha = -10 (or there are none)
  std::vector<ClassResult> classes;  // Car, Pedestrian, Cyclist

  [[nodiscard]] const ClassResult& of(io::ObjectClass cls) const;
  // Mean over the classes with valid ground truth at the level; a class the devkit did not
  // evaluate (no detection of it) counts 0. nullopt when no class has ground truth.
  [[nodiscard]] std::optional<double> mean_ap(Metric metric, std::size_t level,
                                              Interpolation interpolation) const;
  [[nodiscard]] std::optional<double> mean_aos(std::size_t level,
                                               Interpolation interpolation) const;
};

[[nodiscard]] Result evaluate(std::span<const FrameRows> frames, const Options& options = {});

// Exposed for tests: the devkit's three overlap functions (criterion -1: IoU; 0: share of a).
[[nodiscard]] double image_overlap(const Row& a, const Row& b, int criterion) noexcept;
[[nodiscard]] double ground_overlap(const Row& det, const Row& gt, int criterion) noexcept;
[[nodiscard]] double box3d_overlap(const Row& det, const Row& gt, int criterion) noexcept;

}  // namespace mixsup::eval::devkit
