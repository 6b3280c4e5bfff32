#pragma once
// Shared by the pipeline suites: a tiny centerpoint-pillar config (and its anchor-pillar twin)
// (12.8 m x 12.8 m, 8 channels) so a thousand frames take a moment, a weights file of it with
// seeded random (Kaiming) weights written by the offline exporter, and seeded synthetic frames.

#include <cstdint>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/model/config_json.hpp"
#include "mixsup/train/graph_export.hpp"
#include "mixsup/train/graph_trainer.hpp"

namespace mixsup::runtime::testing {

inline detectors::Config tiny_config() {
  detectors::Config c;
  c.grid = {.x_min = 0.0F,
            .x_max = 12.8F,
            .y_min = -6.4F,
            .y_max = 6.4F,
            .z_min = -3.0F,
            .z_max = 1.0F,
            .pillar = 0.32F};
  c.capacity = {.max_points = 2048, .max_pillars = 512};
  c.backbone.pfn_channels = 8;
  c.backbone.channels = {8, 8, 8};
  c.backbone.convs = {1, 1, 1};
  c.backbone.up_channels = 8;
  c.backbone.head_channels = 8;
  // Random weights score low: a low threshold makes sure frames have detections to compare.
  c.decode.score_threshold = 0.05F;
  c.decode.pre_max = 64;
  c.decode.post_max = 16;
  return c;
}

// The same network with anchor-pillar's head. Its class logits start at the 0.01 prior, so the
// threshold is lower still.
inline detectors::Config tiny_anchor_config() {
  detectors::Config c = tiny_config();
  c.architecture = detectors::Architecture::anchor_pillar;
  c.backbone.direction_bins = 2;
  c.decode.score_threshold = 0.02F;
  return c;
}

// centerpoint-pillar with the second stage: 8 proposals, a 3 x 3 grid, 16 points each.
inline detectors::Config tiny_two_stage_config() {
  detectors::Config c = tiny_config();
  c.refine.enabled = true;
  c.refine.proposals = 8;
  c.refine.grid = 3;
  c.refine.max_points = 16;
  c.refine.point_channels = 8;
  c.refine.hidden = 16;
  return c;
}

// The tensors of a two-stage model's file: both trainers', as the training loop writes them.
inline void write_two_stage(const train::GraphTrainer& first, const train::GraphTrainer& second,
                            const std::filesystem::path& path, const detectors::Config& config) {
  std::vector<train::FrozenTensor> tensors = train::frozen_tensors(first);
  for (train::FrozenTensor& t : train::frozen_tensors(second)) {
    tensors.push_back(std::move(t));
  }
  train::write_frozen(tensors, path, detectors::model_name(config), model::config_to_json(config));
}

// Two lists of detections are the same boxes, classes and scores, in the same order.
inline void expect_same_detections(std::span<const detectors::Detection> got,
                                   std::span<const detectors::Detection> want, std::uint64_t frame,
                                   float tolerance) {
  ASSERT_EQ(got.size(), want.size()) << "frame " << frame;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const geometry::Box& a = got[i].box;
    const geometry::Box& b = want[i].box;
    const float ga[] = {a.x, a.y, a.z, a.l, a.w, a.h, a.yaw};
    const float gb[] = {b.x, b.y, b.z, b.l, b.w, b.h, b.yaw};
    for (int k = 0; k < 7; ++k) {
      EXPECT_NEAR(ga[k], gb[k], tolerance)
          << "frame " << frame << " detection " << i << " field " << k;
    }
    EXPECT_EQ(got[i].cls, want[i].cls) << "frame " << frame << " detection " << i;
    EXPECT_NEAR(got[i].score, want[i].score, tolerance) << "frame " << frame;
  }
}

// A weights file of `config` with seeded random weights, as `mixsup export` writes it.
inline std::filesystem::path write_random_weights(const detectors::Config& config,
                                                  const std::string& stem, std::uint64_t seed) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      (stem + "-" + std::to_string(static_cast<unsigned long>(::getpid())) + ".mxw");
  train::GraphTrainerConfig tc;
  tc.replicas = 1;
  tc.threads = 1;
  tc.seed = seed;
  const train::GraphTrainer trainer(detectors::build_graph(config), tc);
  if (config.refine.enabled) {
    const train::GraphTrainer second(detectors::build_refine_graph(config), tc);
    write_two_stage(trainer, second, path, config);
    return path;
  }
  train::export_frozen(trainer, path, detectors::architecture_name(config.architecture),
                       model::config_to_json(config));
  return path;
}

inline float unit(std::mt19937_64& rng) {
  return static_cast<float>(static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

// Ground points over the grid and a slightly wider ring (some out of range), plus a few dense
// blobs standing up from the ground, so the network sees structure.
inline std::vector<geometry::Point> synthetic_frame(std::uint64_t seed, std::size_t points) {
  std::mt19937_64 rng(seed);
  std::vector<geometry::Point> out;
  out.reserve(points);
  const std::size_t blobs = 4;
  float cx[blobs];
  float cy[blobs];
  for (std::size_t b = 0; b < blobs; ++b) {
    cx[b] = 1.0F + 11.0F * unit(rng);
    cy[b] = -5.5F + 11.0F * unit(rng);
  }
  for (std::size_t i = 0; i < points; ++i) {
    geometry::Point p{};
    if (i % 3 == 0) {
      p = {-1.0F + 15.0F * unit(rng), -7.5F + 15.0F * unit(rng), -1.7F + 0.1F * unit(rng),
           unit(rng)};
    } else {
      const std::size_t b = i % blobs;
      p = {cx[b] + 2.0F * (unit(rng) - 0.5F), cy[b] + 1.0F * (unit(rng) - 0.5F),
           -1.7F + 1.6F * unit(rng), unit(rng)};
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace mixsup::runtime::testing
