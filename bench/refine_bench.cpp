// The two-stage models' second stage on one default synthetic 64-beam frame, one thread: RoI
// pooling (the grid of bilinear samples from the BEV map, the points inside each box) and the
// refine network with its decoding, at K = 25, 50 and 100 proposals (the default config's
// first stage and second stage, random weights; seeded car-sized proposals over the grid, so
// every K is full whatever the random first stage would find). The first stage is run once,
// outside the timing: this is what a two-stage model adds per frame.

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/sim/sensor.hpp"

namespace {

namespace det = mixsup::detectors;
namespace nn = mixsup::nn;

void random_tensors(const std::vector<nn::ParamSpec>& specs, std::mt19937_64& rng,
                    std::unordered_map<std::string, std::vector<float>>& out) {
  for (const nn::ParamSpec& p : specs) {
    std::size_t count = 1;
    for (auto d : p.shape) {
      count *= static_cast<std::size_t>(d);
    }
    const std::size_t fan_in =
        p.shape.size() > 1 ? count / static_cast<std::size_t>(p.shape.back()) : 1;
    const double bound = std::sqrt(6.0 / static_cast<double>(fan_in));
    std::vector<float>& v = out[p.name];
    v.resize(count);
    for (float& x : v) {
      x = static_cast<float>((static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0) *
                             (p.shape.size() > 1 ? bound : 0.01));
    }
  }
}

struct RefineFixture {
  explicit RefineFixture(int k) {
    config.refine.enabled = true;
    config.refine.proposals = k;
    graph = det::build_graph(config);
    inference = std::make_unique<det::Inference>(config, graph);
    storage = std::make_unique<det::InferenceStorage>(*inference);
    std::mt19937_64 rng(7);
    random_tensors(graph.frozen_params(), rng, tensors);
    random_tensors(det::build_refine_graph(config).frozen_params(), rng, tensors);
    std::string problem;
    if (inference->bind(
            [&](std::string_view name) -> std::span<const float> {
              const auto it = tensors.find(std::string(name));
              return it == tensors.end() ? std::span<const float>{}
                                         : std::span<const float>(it->second);
            },
            &problem) != nn::Status::ok) {
      throw std::runtime_error(problem);
    }
    frame = mixsup::sim::simulate_frame(mixsup::sim::preset("default"), {}, 3, "000003");
    buffers = storage->buffers();
    const det::PillarStats s = inference->preprocess(frame.points, buffers);
    if (inference->network(s, buffers) != nn::Status::ok) {
      throw std::runtime_error("first stage failed");
    }
    std::uniform_real_distribution<float> ux(config.grid.x_min + 2.0F, config.grid.x_max - 2.0F);
    std::uniform_real_distribution<float> uy(config.grid.y_min + 2.0F, config.grid.y_max - 2.0F);
    std::uniform_real_distribution<float> yaw(-3.14159F, 3.14159F);
    for (int i = 0; i < k; ++i) {
      proposals.push_back({.box = {ux(rng), uy(rng), -0.95F, 3.9F, 1.6F, 1.56F, yaw(rng)},
                           .cls = 0,
                           .score = 0.5F});
    }
  }
  det::Config config{};
  nn::Graph graph;
  std::unique_ptr<det::Inference> inference;
  std::unique_ptr<det::InferenceStorage> storage;
  det::InferenceBuffers buffers{};
  std::unordered_map<std::string, std::vector<float>> tensors;
  mixsup::io::Frame frame;
  std::vector<det::Detection> proposals;
};

RefineFixture& refine_fixture(int k) {
  static std::map<int, std::unique_ptr<RefineFixture>> fixtures;
  auto& f = fixtures[k];
  if (!f) {
    f = std::make_unique<RefineFixture>(k);
  }
  return *f;
}

// Pooling, the refine graph and the refined detections: the whole second stage.
void BM_SecondStage(benchmark::State& state) {
  RefineFixture& f = refine_fixture(static_cast<int>(state.range(0)));
  det::RoiPoolResult pooled;
  det::DecodeResult r;
  for (auto _ : state) {
    pooled = f.inference->pool(f.proposals, f.buffers);
    r = f.inference->refine(pooled, f.buffers);
    if (r.status != nn::Status::ok) {
      state.SkipWithError("second stage failed");
      break;
    }
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(pooled.points);
  state.counters["detections"] = static_cast<double>(r.count);
}
BENCHMARK(BM_SecondStage)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// Pooling alone (grid samples and point gathering).
void BM_RoiPool(benchmark::State& state) {
  RefineFixture& f = refine_fixture(static_cast<int>(state.range(0)));
  det::RoiPoolResult pooled;
  for (auto _ : state) {
    pooled = f.inference->pool(f.proposals, f.buffers);
    benchmark::DoNotOptimize(pooled);
  }
  state.counters["points"] = static_cast<double>(pooled.points);
}
BENCHMARK(BM_RoiPool)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv,
                                            "two-stage second stage, default config, 1 thread");
}
