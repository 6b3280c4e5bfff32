#include "mixsup/detectors/refine.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mixsup/detectors/anchors.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/nn/aligned_buffer.hpp"

namespace mixsup::detectors {
namespace {

std::size_t mask_words(const Config& config) noexcept {
  return (static_cast<std::size_t>(config.refine.proposals) + 63) / 64;
}

// One bilinear sample of every channel at continuous pixel (fr, fc) (pixel centres at integers),
// added with weight 1 into out; taps outside the map count as zero.
void sample_bilinear(nn::ConstTensor bev, float fr, float fc, std::span<float> out) noexcept {
  const std::ptrdiff_t h = bev.shape().h;
  const std::ptrdiff_t w = bev.shape().w;
  const std::ptrdiff_t c = bev.shape().c;
  const float r0f = std::floor(fr);
  const float c0f = std::floor(fc);
  const float ar = fr - r0f;
  const float ac = fc - c0f;
  const auto r0 = static_cast<std::ptrdiff_t>(r0f);
  const auto c0 = static_cast<std::ptrdiff_t>(c0f);
  const float* data = bev.data();
  for (int dr = 0; dr < 2; ++dr) {
    const std::ptrdiff_t r = r0 + dr;
    if (r < 0 || r >= h) {
      continue;
    }
    const float wr = dr == 0 ? 1.0F - ar : ar;
    for (int dc = 0; dc < 2; ++dc) {
      const std::ptrdiff_t col = c0 + dc;
      if (col < 0 || col >= w) {
        continue;
      }
      const float weight = wr * (dc == 0 ? 1.0F - ac : ac);
      const float* px = data + (r * w + col) * c;
      for (std::ptrdiff_t k = 0; k < c; ++k) {
        out[static_cast<std::size_t>(k)] += weight * px[k];
      }
    }
  }
}

// The cell of a continuous cell coordinate, clamped to [0, n - 1] (NaN to 0).
std::ptrdiff_t edge_clamped(float v, std::ptrdiff_t n) noexcept {
  if (!(v >= 0.0F)) {
    return 0;
  }
  const float f = std::floor(v);
  return f >= static_cast<float>(n - 1) ? n - 1 : static_cast<std::ptrdiff_t>(f);
}

struct CellRange {
  std::ptrdiff_t r0 = 0, r1 = -1, c0 = 0, c1 = -1;  // inclusive
};

CellRange cells_of(const Config& config, const geometry::Box& region) noexcept {
  const auto corners = geometry::bev_corners(region);
  float x0 = corners[0].x, x1 = corners[0].x, y0 = corners[0].y, y1 = corners[0].y;
  for (const auto& p : corners) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  const float cell = config.head_cell();
  // Clamped into the map at both ends, as points are (pool_rois): a region or point beyond the
  // edge lands on the edge cells, so no point inside a region is missed.
  const std::ptrdiff_t w = config.head_width();
  const std::ptrdiff_t h = config.head_height();
  CellRange r;
  r.c0 = edge_clamped((x0 - config.grid.x_min) / cell, w);
  r.c1 = edge_clamped((x1 - config.grid.x_min) / cell, w);
  r.r0 = edge_clamped((y0 - config.grid.y_min) / cell, h);
  r.r1 = edge_clamped((y1 - config.grid.y_min) / cell, h);
  return r;
}

void set_cells(const Config& config, const CellRange& r, std::size_t roi, std::size_t words,
               std::span<std::uint64_t> mask, bool on) noexcept {
  const auto w = static_cast<std::size_t>(config.head_width());
  const std::uint64_t bit = std::uint64_t{1} << (roi % 64);
  for (std::ptrdiff_t row = r.r0; row <= r.r1; ++row) {
    for (std::ptrdiff_t col = r.c0; col <= r.c1; ++col) {
      std::uint64_t& word =
          mask[(static_cast<std::size_t>(row) * w + static_cast<std::size_t>(col)) * words +
               roi / 64];
      word = on ? (word | bit) : (word & ~bit);
    }
  }
}

}  // namespace

nn::Graph build_refine_graph(const Config& config) {
  if (const std::string_view problem = validate(config); !problem.empty()) {
    throw std::invalid_argument("refine config: " + std::string(problem));
  }
  if (!config.refine.enabled) {
    throw std::invalid_argument("refine config: the model has no second stage");
  }
  const Refine& r = config.refine;
  // No batch norm: a few dozen sampled proposals a step make poor batch statistics, and the
  // stage is short to train.
  const nn::LayerOptions hidden{
      .bias = true, .batch_norm = false, .activation = nn::Activation::relu};
  const nn::LayerOptions logits{
      .bias = true, .batch_norm = false, .activation = nn::Activation::none};
  nn::Graph g;
  const int grid =
      g.input(std::string(kRoiGridInput), static_cast<std::ptrdiff_t>(roi_grid_features(config)));
  const int points = g.input(std::string(kRoiPointsInput), kRoiPointFeatures);
  const int encoded = g.linear("roi.point_encoder", points, r.point_channels, hidden);
  const int pooled = g.pillar_max("roi.point_pool", encoded);
  const int features = g.concat("roi.features", {grid, pooled});
  const int h1 = g.linear("roi.fc1", features, r.hidden, hidden);
  const int h2 = g.linear("roi.fc2", h1, r.hidden, hidden);
  g.mark_output(g.linear(std::string(kRoiScoreOutput), h2, 1, logits));
  g.mark_output(g.linear(std::string(kRoiBoxOutput), h2, kAnchorResiduals, logits));
  return g;
}

nn::GraphCapacity refine_capacity(const Config& config) {
  const std::ptrdiff_t k = config.refine.proposals;
  const std::ptrdiff_t p = k * config.refine.max_points;
  nn::GraphCapacity c;
  c.points = p;
  c.pillars = k;
  c.batch = 1;
  c.input_shapes = {nn::Shape::matrix(k, static_cast<std::ptrdiff_t>(roi_grid_features(config))),
                    nn::Shape::matrix(p, kRoiPointFeatures)};
  return c;
}

std::size_t roi_grid_features(const Config& config) noexcept {
  const auto g = static_cast<std::size_t>(config.refine.grid);
  return g * g * static_cast<std::size_t>(config.backbone.head_channels);
}

RoiBufferSizes roi_buffer_sizes(const Config& config, std::size_t workspace_floats) noexcept {
  if (!config.refine.enabled) {
    return {};
  }
  const auto k = static_cast<std::size_t>(config.refine.proposals);
  const std::size_t p = k * static_cast<std::size_t>(config.refine.max_points);
  return {
      .proposals = k,
      .grid = nn::aligned_floats(k * roi_grid_features(config)),
      .points = nn::aligned_floats(p * kRoiPointFeatures),
      .point_roi = p,
      .counts = k,
      .seen = k,
      .cell_mask = static_cast<std::size_t>(config.head_width()) *
                   static_cast<std::size_t>(config.head_height()) * mask_words(config),
      .workspace = workspace_floats,
  };
}

geometry::Box roi_region(const Config& config, const geometry::Box& box) noexcept {
  geometry::Box r = box;
  r.l *= config.refine.region_scale;
  r.w *= config.refine.region_scale;
  r.h *= config.refine.region_scale;
  return r;
}

RoiPoolResult pool_rois(const Config& config, nn::ConstTensor bev,
                        std::span<const Detection> proposals, std::span<const float> points,
                        std::size_t stride, const RoiBuffers& b) noexcept {
  RoiPoolResult result;
  const auto k_max = static_cast<std::size_t>(config.refine.proposals);
  const std::size_t k = proposals.size();
  const RoiBufferSizes need = roi_buffer_sizes(config, 0);
  const std::size_t channels = static_cast<std::size_t>(config.backbone.head_channels);
  if (!config.refine.enabled || k > k_max || stride < 4 || points.size() % stride != 0 ||
      bev.shape().n != 1 || bev.shape().h != config.head_height() ||
      bev.shape().w != config.head_width() ||
      bev.shape().c != static_cast<std::ptrdiff_t>(channels)) {
    result.status = nn::Status::invalid_argument;
    return result;
  }
  if (b.proposals.size() < k || b.grid.size() < need.grid || b.points.size() < need.points ||
      b.point_roi.size() < need.point_roi || b.counts.size() < need.counts ||
      b.seen.size() < need.seen || b.cell_mask.size() < need.cell_mask) {
    result.status = nn::Status::buffer_too_small;
    return result;
  }
  if (proposals.data() != b.proposals.data()) {
    std::copy(proposals.begin(), proposals.end(), b.proposals.begin());
  }
  const std::span<const Detection> rois(b.proposals.data(), k);
  const float cell = config.head_cell();
  const int g = config.refine.grid;
  const std::size_t per_roi = roi_grid_features(config);
  std::fill_n(b.grid.begin(), k * per_roi, 0.0F);
  const std::size_t words = mask_words(config);
  for (std::size_t i = 0; i < k; ++i) {
    const geometry::Box region = roi_region(config, rois[i].box);
    const float cs = std::cos(region.yaw);
    const float sn = std::sin(region.yaw);
    for (int a = 0; a < g; ++a) {
      const float u = ((static_cast<float>(a) + 0.5F) / static_cast<float>(g) - 0.5F) * region.l;
      for (int c = 0; c < g; ++c) {
        const float v = ((static_cast<float>(c) + 0.5F) / static_cast<float>(g) - 0.5F) * region.w;
        const float x = region.x + u * cs - v * sn;
        const float y = region.y + u * sn + v * cs;
        sample_bilinear(
            bev, (y - config.grid.y_min) / cell - 0.5F, (x - config.grid.x_min) / cell - 0.5F,
            b.grid.subspan(i * per_roi + static_cast<std::size_t>(a * g + c) * channels, channels));
      }
    }
    set_cells(config, cells_of(config, region), i, words, b.cell_mask, true);
    b.counts[i] = 0;
  }

  // Two passes over the points: count each region's points, then keep an even subsample of at
  // most max_points of them (point m of n kept where floor(m * cap / n) steps up).
  const std::size_t n_points = points.size() / stride;
  const auto head_w = static_cast<std::size_t>(config.head_width());
  const auto head_h = static_cast<std::size_t>(config.head_height());
  const auto cap = static_cast<std::int64_t>(config.refine.max_points);
  const auto visit = [&](auto&& on_point) {
    for (std::size_t p = 0; p < n_points; ++p) {
      const float* row = points.data() + p * stride;
      const std::size_t cell_index =
          (static_cast<std::size_t>(edge_clamped((row[1] - config.grid.y_min) / cell,
                                                 static_cast<std::ptrdiff_t>(head_h))) *
               head_w +
           static_cast<std::size_t>(edge_clamped((row[0] - config.grid.x_min) / cell,
                                                 static_cast<std::ptrdiff_t>(head_w)))) *
          words;
      for (std::size_t wd = 0; wd < words; ++wd) {
        std::uint64_t bits = b.cell_mask[cell_index + wd];
        while (bits != 0) {
          const std::size_t i = wd * 64 + static_cast<std::size_t>(std::countr_zero(bits));
          bits &= bits - 1;
          const geometry::Point pt{row[0], row[1], row[2], row[3]};
          if (geometry::point_in_box(pt, roi_region(config, rois[i].box),
                                     geometry::Region::box3d)) {
            on_point(i, pt);
          }
        }
      }
    }
  };
  visit([&](std::size_t i, const geometry::Point&) { ++b.counts[i]; });
  std::fill_n(b.seen.begin(), k, 0);
  std::size_t rows = 0;
  visit([&](std::size_t i, const geometry::Point& pt) {
    const std::int64_t n = b.counts[i];
    const std::int64_t m = b.seen[i]++;
    if (n > cap && (m + 1) * cap / n == m * cap / n) {
      return;
    }
    const geometry::Box region = roi_region(config, rois[i].box);
    const float dx = pt.x - region.x;
    const float dy = pt.y - region.y;
    const float cs = std::cos(region.yaw);
    const float sn = std::sin(region.yaw);
    const float u = dx * cs + dy * sn;
    const float v = -dx * sn + dy * cs;
    const float t = pt.z - region.z;
    float* out = b.points.data() + rows * kRoiPointFeatures;
    out[0] = u;
    out[1] = v;
    out[2] = t;
    out[3] = u / region.l;
    out[4] = v / region.w;
    out[5] = t / region.h;
    out[6] = pt.intensity;
    b.point_roi[rows] = static_cast<std::int32_t>(i);
    ++rows;
  });
  for (std::size_t i = 0; i < k; ++i) {
    set_cells(config, cells_of(config, roi_region(config, rois[i].box)), i, words, b.cell_mask,
              false);
  }
  result.proposals = static_cast<std::int32_t>(k);
  result.points = static_cast<std::int32_t>(rows);
  return result;
}

std::size_t refine_detections(std::span<const Detection> proposals,
                              std::span<const float> score_logits, std::span<const float> residuals,
                              std::span<Detection> out) noexcept {
  const std::size_t k = proposals.size();
  if (score_logits.size() < k || residuals.size() < k * kAnchorResiduals || out.size() < k) {
    return 0;
  }
  for (std::size_t i = 0; i < k; ++i) {
    Detection d;
    d.cls = proposals[i].cls;
    d.box = decode_residuals(proposals[i].box,
                             std::span<const float, kAnchorResiduals>(
                                 residuals.data() + i * kAnchorResiduals, kAnchorResiduals));
    const float second = 1.0F / (1.0F + std::exp(-score_logits[i]));
    d.score = std::sqrt(std::max(0.0F, proposals[i].score) * second);
    // Insertion by score, best first; equal scores keep proposal order.
    std::size_t j = i;
    while (j > 0 && out[j - 1].score < d.score) {
      out[j] = out[j - 1];
      --j;
    }
    out[j] = d;
  }
  return k;
}

}  // namespace mixsup::detectors
