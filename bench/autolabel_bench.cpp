// The automatic labeller's speed on default simulated frames (about 120k points each): lifting
// the simulated front camera's masks to the points, and SAR on them. The target is SAR on a
// 120k-point frame in under 50 ms on one core. BM_SarAllObjects is the harder case: every point
// of every label object around the car (not only the camera's view) is foreground, its masks
// the true instances cut in two along the point order, as a 360-degree camera rig would give.

#include <cstdint>
#include <map>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/autolabel/lift.hpp"
#include "mixsup/autolabel/masks.hpp"
#include "mixsup/autolabel/sar.hpp"
#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/sim/camera.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

namespace {

namespace al = mixsup::autolabel;
namespace io = mixsup::io;
namespace sim = mixsup::sim;
constexpr std::uint64_t kFrames = 4;

struct Case {
  io::Frame frame;
  al::MaskImage masks;
  al::PointMasks lifted;
  al::PointMasks all_objects;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = [] {
    std::vector<Case> out;
    for (std::uint64_t s = 1; s <= kFrames; ++s) {
      Case k;
      const sim::Scene scene = sim::make_scene(sim::preset("default"), s);
      k.frame = sim::render_frame(scene, sim::SensorConfig{}, s, "bench");
      const sim::CameraMaps maps = sim::render_camera(scene, sim::synthetic_calib(), 1.73F);
      const sim::SegmenterMasks seg = sim::segment(scene, maps, sim::MaskFaults{}, s);
      k.masks = al::MaskImage(seg.width, seg.height);
      k.masks.mask = seg.mask;
      for (std::size_t p = 0; p < seg.cls.size(); ++p) {
        k.masks.cls[p] =
            seg.cls[p] < 0
                ? std::uint8_t{0}
                : al::mask_class_code(io::object_type(static_cast<io::ObjectClass>(seg.cls[p])));
      }
      k.lifted = al::lift_masks(k.frame.points, *k.frame.calib, k.masks);
      const std::size_t n = k.frame.points.size();
      k.all_objects.mask.assign(n, 0);
      k.all_objects.cls.assign(n, 0);
      k.all_objects.in_image.assign(n, 1);
      std::map<std::int32_t, io::ObjectType> type_of;
      for (const io::Object& o : k.frame.objects) {
        type_of[o.instance_id] = o.type;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const auto it = type_of.find(k.frame.instance[i]);
        if (it != type_of.end()) {
          k.all_objects.mask[i] = static_cast<std::uint16_t>(2 * it->first + 1 + (i % 2));
          k.all_objects.cls[i] = al::mask_class_code(it->second);
        }
      }
      out.push_back(std::move(k));
    }
    return out;
  }();
  return c;
}

std::size_t foreground(const al::PointMasks& m) {
  std::size_t n = 0;
  for (const std::uint8_t c : m.cls) {
    n += c != 0 ? 1 : 0;
  }
  return n;
}

void BM_Lift(benchmark::State& state) {
  const auto& c = cases();
  std::uint64_t i = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const Case& k = c[i++ % kFrames];
    const al::PointMasks m = al::lift_masks(k.frame.points, *k.frame.calib, k.masks);
    points += k.frame.points.size();
    benchmark::DoNotOptimize(m.mask.data());
  }
  state.counters["points/frame"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Lift)->Unit(benchmark::kMillisecond);

void run_sar(benchmark::State& state, al::PointMasks Case::*which) {
  const auto& c = cases();
  al::SarScratch scratch;
  std::uint64_t i = 0;
  std::size_t points = 0;
  std::size_t fg = 0;
  for (auto _ : state) {
    const Case& k = c[i++ % kFrames];
    const al::Segments s = al::refine(k.frame.points, k.*which, {}, scratch);
    points += k.frame.points.size();
    fg += foreground(k.*which);
    benchmark::DoNotOptimize(s.instance.data());
  }
  const auto it = static_cast<double>(state.iterations());
  state.counters["points/frame"] = static_cast<double>(points) / it;
  state.counters["foreground/frame"] = static_cast<double>(fg) / it;
}

// The figure to quote: SAR on the lifted masks of the simulated front camera.
void BM_Sar(benchmark::State& state) {
  run_sar(state, &Case::lifted);
}
BENCHMARK(BM_Sar)->Unit(benchmark::kMillisecond);

void BM_SarAllObjects(benchmark::State& state) {
  run_sar(state, &Case::all_objects);
}
BENCHMARK(BM_SarAllObjects)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "autolabel_bench: lift and SAR");
}
