// The default centerpoint-pillar model on one default synthetic 64-beam frame, one thread:
// pillarisation, the network, decoding, and the three together. The target (issue 5) is a
// network forward <= 25 ms on one core. Weights are random (scaled so activations neither
// vanish nor explode); speed does not depend on their values except in decoding, whose
// candidate count is reported.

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
#include "mixsup/sim/sensor.hpp"

namespace {

namespace det = mixsup::detectors;
namespace nn = mixsup::nn;

// 2 * multiply-adds of every convolution and linear layer at the frame's sizes.
double network_flop(const nn::Graph& g, const det::Config& c, double points) {
  double flop = 0.0;
  std::vector<double> ch(g.nodes().size(), 0.0);
  std::vector<double> px(g.nodes().size(), 0.0);
  const double canvas = static_cast<double>(c.grid.width()) * c.grid.height();
  for (std::size_t i = 0; i < g.nodes().size(); ++i) {
    const nn::Node& n = g.nodes()[i];
    ch[i] = static_cast<double>(n.channels);
    const double in_c = n.inputs.empty() ? 0.0 : ch[static_cast<std::size_t>(n.inputs[0])];
    const double in_px = n.inputs.empty() ? points : px[static_cast<std::size_t>(n.inputs[0])];
    switch (n.op) {
      case nn::OpKind::input:
        px[i] = points;
        break;
      case nn::OpKind::linear:
        px[i] = in_px;
        flop += 2 * in_c * ch[i] * in_px;
        break;
      case nn::OpKind::pillar_max:
        px[i] = 0;
        break;
      case nn::OpKind::scatter_to_bev:
        px[i] = canvas;
        break;
      case nn::OpKind::conv2d:
        px[i] = in_px / (n.conv.stride * n.conv.stride);
        flop += 2.0 * n.conv.kernel * n.conv.kernel * in_c * ch[i] * px[i];
        break;
      case nn::OpKind::conv_transpose2d:
        px[i] = in_px * n.deconv.stride * n.deconv.stride;
        flop += 2.0 * in_c * ch[i] * px[i];
        break;
      default:
        px[i] = in_px;
        break;
    }
  }
  return flop;
}

struct Fixture {
  Fixture() : graph(det::build_graph(config)), inference(config, graph), storage(inference) {
    std::mt19937_64 rng(7);
    for (const nn::ParamSpec& p : graph.frozen_params()) {
      std::size_t count = 1;
      for (auto d : p.shape)
        count *= static_cast<std::size_t>(d);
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
  }
  det::Config config{};
  nn::Graph graph;
  det::Inference inference;
  det::InferenceStorage storage;
  det::InferenceBuffers buffers{};
  std::unordered_map<std::string, std::vector<float>> tensors;
  mixsup::io::Frame frame;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Pillarize(benchmark::State& state) {
  Fixture& f = fixture();
  det::PillarStats s;
  for (auto _ : state) {
    s = f.inference.preprocess(f.frame.points, f.buffers);
    benchmark::DoNotOptimize(s);
  }
  state.counters["points"] = s.points_in;
  state.counters["kept"] = s.points_kept;
  state.counters["pillars"] = s.pillars;
}
BENCHMARK(BM_Pillarize)->Unit(benchmark::kMillisecond);

void BM_Network(benchmark::State& state) {
  Fixture& f = fixture();
  const det::PillarStats s = f.inference.preprocess(f.frame.points, f.buffers);
  for (auto _ : state) {
    if (f.inference.network(s, f.buffers) != nn::Status::ok) {
      state.SkipWithError("network failed");
      break;
    }
  }
  const double flop = network_flop(f.graph, f.config, s.points_kept);
  state.counters["GFLOP"] = flop * 1e-9;
  state.counters["GFLOP/s"] = benchmark::Counter(
      flop, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
  state.counters["workspace_MB"] = static_cast<double>(f.inference.graph_workspace_floats()) * 4e-6;
}
BENCHMARK(BM_Network)->Unit(benchmark::kMillisecond);

void BM_Decode(benchmark::State& state) {
  Fixture& f = fixture();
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
BENCHMARK(BM_Decode)->Unit(benchmark::kMillisecond);

void BM_EndToEnd(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    const det::InferenceResult r = f.inference.run(f.frame.points, f.buffers);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_EndToEnd)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv,
                                            "centerpoint-pillar, default config, 1 thread");
}
