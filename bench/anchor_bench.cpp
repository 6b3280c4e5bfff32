// anchor-pillar on one default synthetic 64-beam frame, one thread: the network forward and
// decode_anchors of the default config (random weights), and the training side's cost per
// sample: MixSup's anchor assignment (SECOND's box matching plus box-cluster IoU) on the frame's
// labels at a 10 % box share, beside centerpoint's assignment of the same labels.

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/sim/sensor.hpp"
#include "mixsup/train/assign/anchor_assign.hpp"
#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace {

namespace det = mixsup::detectors;
namespace nn = mixsup::nn;
namespace train = mixsup::train;

det::Config anchor_config() {
  det::Config c;
  c.architecture = det::Architecture::anchor_pillar;
  c.backbone.direction_bins = 2;
  return c;
}

struct AnchorFixture {
  AnchorFixture() : graph(det::build_graph(config)), inference(config, graph), storage(inference) {
    std::mt19937_64 rng(7);
    for (const nn::ParamSpec& p : graph.frozen_params()) {
      std::size_t count = 1;
      for (auto d : p.shape) {
        count *= static_cast<std::size_t>(d);
      }
      const std::size_t fan_in =
          p.shape.size() > 1 ? count / static_cast<std::size_t>(p.shape.back()) : 1;
      const double bound = std::sqrt(6.0 / static_cast<double>(fan_in));
      std::vector<float>& v = tensors[p.name];
      v.resize(count);
      for (float& x : v) {
        x = static_cast<float>((static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0) *
                               (p.shape.size() > 1 ? bound : 0.01));
      }
    }
    std::string problem;
    if (inference.bind(
            [&](std::string_view name) -> std::span<const float> {
              const auto it = tensors.find(std::string(name));
              return it == tensors.end() ? std::span<const float>{}
                                         : std::span<const float>(it->second);
            },
            &problem) != nn::Status::ok) {
      throw std::runtime_error(problem);
    }
    frame = mixsup::sim::simulate_frame(mixsup::sim::preset("default"), {}, 3, "000003");
    buffers = storage.buffers();
    mixsup::labels::LabelConfig lc;  // MixSup's 10 % of the objects as boxes
    const mixsup::labels::LabelSet set = mixsup::labels::make_label_set(std::span(&frame, 1), lc);
    sample = train::make_sample(frame, set.frames[0]);
  }
  det::Config config = anchor_config();
  nn::Graph graph;
  det::Inference inference;
  det::InferenceStorage storage;
  det::InferenceBuffers buffers{};
  std::unordered_map<std::string, std::vector<float>> tensors;
  mixsup::io::Frame frame;
  train::Sample sample;
};

AnchorFixture& anchor_fixture() {
  static AnchorFixture f;
  return f;
}

void BM_AnchorNetwork(benchmark::State& state) {
  AnchorFixture& f = anchor_fixture();
  const det::PillarStats s = f.inference.preprocess(f.frame.points, f.buffers);
  for (auto _ : state) {
    if (f.inference.network(s, f.buffers) != nn::Status::ok) {
      state.SkipWithError("network failed");
      break;
    }
  }
  state.counters["points"] = s.points_kept;
}
BENCHMARK(BM_AnchorNetwork)->Unit(benchmark::kMillisecond);

void BM_AnchorDecode(benchmark::State& state) {
  AnchorFixture& f = anchor_fixture();
  const det::PillarStats s = f.inference.preprocess(f.frame.points, f.buffers);
  (void)f.inference.network(s, f.buffers);
  det::DecodeResult r;
  for (auto _ : state) {
    r = f.inference.postprocess(f.buffers);
    benchmark::DoNotOptimize(r);
  }
  state.counters["candidates"] = static_cast<double>(r.candidates);
  state.counters["detections"] = static_cast<double>(r.count);
}
BENCHMARK(BM_AnchorDecode)->Unit(benchmark::kMillisecond);

void BM_AnchorAssign(benchmark::State& state) {
  AnchorFixture& f = anchor_fixture();
  train::AnchorAssignConfig ac;
  ac.model = f.config;
  train::AnchorTargets t;
  for (auto _ : state) {
    train::assign_anchors(f.sample, ac, t);
    benchmark::DoNotOptimize(t.positives);
  }
  state.counters["points"] = static_cast<double>(f.sample.points.size());
  state.counters["boxes"] = static_cast<double>(f.sample.boxes.size());
  state.counters["clusters"] = static_cast<double>(f.sample.clusters.size());
  state.counters["positives"] = static_cast<double>(t.positives);
  state.counters["cluster_pos"] = static_cast<double>(t.cluster_positives);
}
BENCHMARK(BM_AnchorAssign)->Unit(benchmark::kMillisecond);

void BM_CenterAssign(benchmark::State& state) {
  AnchorFixture& f = anchor_fixture();
  train::AssignConfig ac;
  ac.geometry = {.x_min = f.config.grid.x_min,
                 .y_min = f.config.grid.y_min,
                 .cell = f.config.head_cell(),
                 .rows = f.config.head_height(),
                 .cols = f.config.head_width()};
  train::Targets t;
  for (auto _ : state) {
    train::assign(f.sample, ac, t);
    benchmark::DoNotOptimize(t.num_peaks);
  }
}
BENCHMARK(BM_CenterAssign)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "anchor-pillar, default config, 1 thread");
}
