#include "mixsup/train/assign/anchor_assign.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/train/assign/error.hpp"

#include "anchor_point_counts.hpp"

namespace mixsup::train {
namespace {

constexpr std::int32_t kA = detectors::kAnchorsPerCell;

// The anchor's rectangle half extents on x and y (the turned anchor has l along y).
std::array<double, 2> anchor_half_extents(const detectors::Config& m, std::int32_t a) {
  const detectors::BoxSize& s =
      m.decode.size_prior[static_cast<std::size_t>(detectors::anchor_class(a))];
  return a % detectors::kAnchorRotations == 0 ? std::array<double, 2>{0.5 * s[0], 0.5 * s[1]}
                                              : std::array<double, 2>{0.5 * s[1], 0.5 * s[0]};
}

// Head cells [first, last] whose anchors (half extent `half`) may overlap [lo, hi] on one axis.
std::array<std::int32_t, 2> cells_reaching(double origin, double cell, std::int32_t n, double lo,
                                           double hi, double half) {
  const double first = std::floor((lo - half - origin) / cell - 0.5);
  const double last = std::ceil((hi + half - origin) / cell - 0.5);
  return {static_cast<std::int32_t>(std::clamp(first, 0.0, static_cast<double>(n - 1))),
          static_cast<std::int32_t>(std::clamp(last, -1.0, static_cast<double>(n - 1)))};
}

void check_threshold(float v, const char* what, std::size_t k) {
  if (!(v >= 0.0F && v <= 1.0F)) {
    throw AssignError(std::string("anchor assign: ") + what + "[" + std::to_string(k) +
                      "] = " + std::to_string(v) + " is outside [0, 1]");
  }
}

}  // namespace

void validate(const AnchorAssignConfig& config) {
  if (const std::string_view p = detectors::validate(config.model); !p.empty()) {
    throw AssignError("anchor assign: model config: " + std::string(p));
  }
  for (std::size_t k = 0; k < io::kNumObjectClasses; ++k) {
    check_threshold(config.matched[k], "matched", k);
    check_threshold(config.unmatched[k], "unmatched", k);
    check_threshold(config.cluster_positive[k], "cluster_positive", k);
    check_threshold(config.cluster_negative[k], "cluster_negative", k);
    if (config.unmatched[k] > config.matched[k]) {
      throw AssignError("anchor assign: unmatched[" + std::to_string(k) + "] exceeds matched");
    }
    // A zero lower threshold would make every anchor "touched" by a cluster ignored.
    if (!(config.cluster_negative[k] > 0.0F) ||
        config.cluster_negative[k] > config.cluster_positive[k]) {
      throw AssignError("anchor assign: need 0 < cluster_negative <= cluster_positive (class " +
                        std::to_string(k) + ")");
    }
  }
}

AnchorTargets assign_anchors(const Sample& sample, const AnchorAssignConfig& config) {
  AnchorTargets t;
  assign_anchors(sample, config, t);
  return t;
}

void assign_anchors(const Sample& sample, const AnchorAssignConfig& config, AnchorTargets& out) {
  validate(config);
  const detectors::Config& m = config.model;
  const std::int32_t rows = m.head_height();
  const std::int32_t cols = m.head_width();
  const double cell = m.head_cell();
  const auto n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * kA;
  out.labels.assign(n, AnchorLabel::negative);
  out.box_iou.assign(n, 0.0F);
  out.cluster_iou.assign(n, 0.0F);
  out.entries.clear();
  out.positives = out.cluster_positives = out.negatives = out.box_positives = 0;
  out.unmatched_boxes = out.unmatched_clusters = 0;
  const auto index = [&](std::int32_t row, std::int32_t col, std::int32_t a) {
    return (static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
            static_cast<std::size_t>(col)) *
               kA +
           static_cast<std::size_t>(a);
  };

  // Box labels: every anchor's best box of its class, and every box's best anchors.
  std::vector<std::int32_t> box_of(n, -1);
  std::vector<float> best_of_box(sample.boxes.size(), 0.0F);
  const auto for_each_candidate = [&](const SampleBox& b, auto&& f) {
    const double reach = 0.5 * std::hypot(static_cast<double>(b.box.l), b.box.w);
    for (std::int32_t r = 0; r < detectors::kAnchorRotations; ++r) {
      const std::int32_t a = static_cast<std::int32_t>(b.cls) * detectors::kAnchorRotations + r;
      const auto [hx, hy] = anchor_half_extents(m, a);
      const auto cs =
          cells_reaching(m.grid.x_min, cell, cols, b.box.x - reach, b.box.x + reach, hx);
      const auto rs =
          cells_reaching(m.grid.y_min, cell, rows, b.box.y - reach, b.box.y + reach, hy);
      for (std::int32_t row = rs[0]; row <= rs[1]; ++row) {
        for (std::int32_t col = cs[0]; col <= cs[1]; ++col) {
          const float iou = geometry::iou_bev_nearest(detectors::anchor_box(m, row, col, a), b.box);
          if (iou > 0.0F) {
            f(index(row, col, a), iou);
          }
        }
      }
    }
  };
  for (std::size_t j = 0; j < sample.boxes.size(); ++j) {
    const SampleBox& b = sample.boxes[j];
    if (const geometry::BoxError e = geometry::check_box(b.box); e != geometry::BoxError::none) {
      throw AssignError("anchor assign: a box label of frame '" + sample.frame_id +
                        "': " + std::string(geometry::describe(e)));
    }
    for_each_candidate(b, [&](std::size_t i, float iou) {
      if (iou > out.box_iou[i]) {  // ties: the earlier box keeps the anchor
        out.box_iou[i] = iou;
        box_of[i] = static_cast<std::int32_t>(j);
      }
      best_of_box[j] = std::max(best_of_box[j], iou);
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto k =
        static_cast<std::size_t>(detectors::anchor_class(static_cast<std::int32_t>(i % kA)));
    if (out.box_iou[i] >= config.matched[k]) {
      out.labels[i] = AnchorLabel::positive;
    } else if (out.box_iou[i] >= config.unmatched[k]) {
      out.labels[i] = AnchorLabel::ignore;
    }
  }
  for (std::size_t j = 0; j < sample.boxes.size(); ++j) {
    if (!(best_of_box[j] > 0.0F)) {
      ++out.unmatched_boxes;
      continue;
    }
    for_each_candidate(sample.boxes[j], [&](std::size_t i, float iou) {
      if (iou == best_of_box[j]) {
        out.labels[i] = AnchorLabel::positive;
        box_of[i] = static_cast<std::int32_t>(j);
      }
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (out.labels[i] != AnchorLabel::positive) {
      continue;
    }
    const SampleBox& b = sample.boxes[static_cast<std::size_t>(box_of[i])];
    const auto a = static_cast<std::int32_t>(i % kA);
    const auto c = static_cast<std::int32_t>(i / kA);
    AnchorRegressionEntry e;
    e.anchor = static_cast<std::uint32_t>(i);
    e.cls = b.cls;
    e.target = detectors::encode_residuals(detectors::anchor_box(m, c / cols, c % cols, a), b.box);
    e.direction = detectors::direction_bin(b.box.yaw);
    out.entries.push_back(e);
  }
  out.box_positives = out.entries.size();

  // Cluster labels: box-cluster IoU through per-shape point counts, built only for the shapes
  // of classes that have clusters.
  std::array<std::optional<detail::AnchorEdges>, kA> x_edges;
  std::array<std::optional<detail::AnchorEdges>, kA> y_edges;
  std::array<std::unique_ptr<detail::AnchorShapeCounts>, kA> counts;
  detail::BinTable table;
  std::vector<std::array<std::int32_t, 2>> cluster_bins;
  for (const SampleCluster& cluster : sample.clusters) {
    std::size_t size = 0;
    for (const std::uint32_t id : cluster.point_ids) {
      if (id >= sample.points.size()) {
        throw AssignError("anchor assign: a cluster of frame '" + sample.frame_id +
                          "' names point " + std::to_string(id) + " of " +
                          std::to_string(sample.points.size()));
      }
      const geometry::Point& p = sample.points[id];
      size += std::isfinite(p.x) && std::isfinite(p.y) ? 1U : 0U;
    }
    float best = 0.0F;
    for (std::int32_t r = 0; r < detectors::kAnchorRotations && size > 0; ++r) {
      const std::int32_t a =
          static_cast<std::int32_t>(cluster.cls) * detectors::kAnchorRotations + r;
      const auto s = static_cast<std::size_t>(a);
      if (!counts[s]) {
        const auto [hx, hy] = anchor_half_extents(m, a);
        x_edges[s].emplace(m.grid.x_min, cell, cols, hx);
        y_edges[s].emplace(m.grid.y_min, cell, rows, hy);
        counts[s] =
            std::make_unique<detail::AnchorShapeCounts>(*x_edges[s], *y_edges[s], sample.points);
      }
      const detail::AnchorShapeCounts& shape = *counts[s];
      std::int32_t bx0 = shape.x.bins();
      std::int32_t bx1 = -1;
      std::int32_t by0 = shape.y.bins();
      std::int32_t by1 = -1;
      cluster_bins.clear();
      for (const std::uint32_t id : cluster.point_ids) {
        const geometry::Point& p = sample.points[id];
        if (shape.x.in_reach(p.x) && shape.y.in_reach(p.y)) {
          const std::array<std::int32_t, 2> b = {shape.x.bin(p.x), shape.y.bin(p.y)};
          cluster_bins.push_back(b);
          bx0 = std::min(bx0, b[0]);
          bx1 = std::max(bx1, b[0]);
          by0 = std::min(by0, b[1]);
          by1 = std::max(by1, b[1]);
        }
      }
      if (cluster_bins.empty()) {
        continue;  // no point of it lies where an anchor of this shape reaches
      }
      table.reset(bx0, by0, bx1 - bx0 + 1, by1 - by0 + 1);
      for (const std::array<std::int32_t, 2>& b : cluster_bins) {
        table.add(b[0], b[1]);
      }
      table.finish();
      for (std::int32_t row = 0; row < rows; ++row) {
        if (shape.y.lo(row) > by1 || shape.y.hi(row) <= by0) {
          continue;
        }
        for (std::int32_t col = 0; col < cols; ++col) {
          if (shape.x.lo(col) > bx1 || shape.x.hi(col) <= bx0) {
            continue;
          }
          const std::uint32_t inter =
              table.count(shape.x.lo(col), shape.x.hi(col), shape.y.lo(row), shape.y.hi(row));
          if (inter == 0) {
            continue;
          }
          const std::uint32_t in_rect = shape.in_anchor(row, col);
          const auto iou =
              static_cast<float>(static_cast<double>(inter) / (static_cast<double>(in_rect) +
                                                               static_cast<double>(size) - inter));
          float& slot = out.cluster_iou[index(row, col, a)];
          slot = std::max(slot, iou);
          best = std::max(best, iou);
        }
      }
    }
    if (!(best >= config.cluster_positive[static_cast<std::size_t>(cluster.cls)])) {
      ++out.unmatched_clusters;
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    const auto k =
        static_cast<std::size_t>(detectors::anchor_class(static_cast<std::int32_t>(i % kA)));
    const float ci = out.cluster_iou[i];
    if (ci >= config.cluster_positive[k]) {
      out.labels[i] = AnchorLabel::positive;
      ++out.cluster_positives;
    } else if (ci >= config.cluster_negative[k]) {
      out.labels[i] = AnchorLabel::ignore;
    }
    out.positives += out.labels[i] == AnchorLabel::positive ? 1U : 0U;
    out.negatives += out.labels[i] == AnchorLabel::negative ? 1U : 0U;
  }
}

}  // namespace mixsup::train
