// The synthetic LiDAR's speed: scene generation, ray casting, and both together for one default
// frame (HDL-64E-like, 64 x 2000 rays, about 120k points). The target is <= 100 ms per frame on
// one core. Seeds cycle over 8 scenes so the figure is not one lucky street.

#include <cstdint>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

namespace {

namespace sim = mixsup::sim;
constexpr std::uint64_t kSeeds = 8;

void BM_MakeScene(benchmark::State& state) {
  const sim::ScenePreset preset = sim::preset("default");
  std::uint64_t seed = 0;
  std::size_t primitives = 0;
  for (auto _ : state) {
    const sim::Scene scene = sim::make_scene(preset, 1 + seed++ % kSeeds);
    primitives += scene.primitives.size();
    benchmark::DoNotOptimize(scene.primitives.data());
  }
  state.counters["primitives/frame"] =
      static_cast<double>(primitives) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MakeScene)->Unit(benchmark::kMillisecond);

void BM_RenderFrame(benchmark::State& state) {
  std::vector<sim::Scene> scenes;
  for (std::uint64_t s = 1; s <= kSeeds; ++s) {
    scenes.push_back(sim::make_scene(sim::preset("default"), s));
  }
  const sim::SensorConfig sensor;
  std::uint64_t i = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const mixsup::io::Frame f = sim::render_frame(scenes[i % kSeeds], sensor, i, "bench");
    ++i;
    points += f.points.size();
    benchmark::DoNotOptimize(f.points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["points/frame"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

// The figure to quote: a whole default frame, scene and ray casting.
void BM_SimulateFrame(benchmark::State& state) {
  const sim::ScenePreset preset = sim::preset("default");
  const sim::SensorConfig sensor;
  std::uint64_t seed = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const mixsup::io::Frame f = sim::simulate_frame(preset, sensor, 1 + seed++ % kSeeds, "bench");
    points += f.points.size();
    benchmark::DoNotOptimize(f.points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["points/frame"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SimulateFrame)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "sim_bench: synthetic LiDAR frames");
}
