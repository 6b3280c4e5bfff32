// Rotated IoU, points-in-boxes and NMS at the sizes the detectors meet: up to 4,096 candidate
// boxes per frame (CenterPoint's pre-NMS top-K) and a 64-beam frame of about 120k points.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/geometry/nms.hpp"
#include "mixsup/geometry/points_in_box.hpp"

namespace {

using mixsup::geometry::BevFootprint;
using mixsup::geometry::Box;
using mixsup::geometry::Point;
using mixsup::geometry::Region;

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  float uniform(double lo, double hi) {
    return static_cast<float>(lo + (hi - lo) * static_cast<double>(gen_() >> 8) / (1U << 24));
  }

 private:
  std::mt19937 gen_;
};

// Detector-like candidates: a few hundred objects on a 100 m x 100 m patch, each proposed many
// times with jittered centre, size and heading, plus a sprinkle of isolated false positives.
struct Candidates {
  std::vector<Box> boxes;
  std::vector<float> scores;
};

Candidates make_candidates(std::size_t n, std::uint32_t seed) {
  Rng rng(seed);
  Candidates c;
  std::vector<Box> objects;
  for (int i = 0; i < 300; ++i) {
    objects.push_back({rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-1.5, 0.0),
                       rng.uniform(3.5, 5.0), rng.uniform(1.6, 2.0), rng.uniform(1.4, 1.8),
                       rng.uniform(-std::numbers::pi, std::numbers::pi)});
  }
  while (c.boxes.size() < n) {
    if (c.boxes.size() % 8 == 7) {
      c.boxes.push_back({rng.uniform(-50, 50), rng.uniform(-50, 50), -1.0F, 0.8F, 0.8F, 1.7F,
                         rng.uniform(-3, 3)});
      c.scores.push_back(rng.uniform(0.0, 0.3));
      continue;
    }
    const Box& o = objects[c.boxes.size() % objects.size()];
    c.boxes.push_back({o.x + rng.uniform(-0.6, 0.6), o.y + rng.uniform(-0.6, 0.6), o.z,
                       o.l * rng.uniform(0.9, 1.1), o.w * rng.uniform(0.9, 1.1), o.h,
                       o.yaw + rng.uniform(-0.2, 0.2)});
    c.scores.push_back(rng.uniform(0.0, 1.0));
  }
  return c;
}

// A ring-shaped cloud like a 64-beam sweep: dense near the sensor, sparse far away.
std::vector<Point> make_cloud(std::size_t n, std::uint32_t seed) {
  Rng rng(seed);
  std::vector<Point> pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = 2.0F + 68.0F * rng.uniform(0.0, 1.0) * rng.uniform(0.0, 1.0);
    const float a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    pts.push_back({r * std::cos(a), r * std::sin(a), rng.uniform(-2.0, 1.0), 0.5F});
  }
  return pts;
}

// Pairs of proposals of the same object, so every test does a real polygon intersection.
struct Pairs {
  std::vector<Box> a;
  std::vector<Box> b;
};

Pairs make_pairs(std::size_t n, std::uint32_t seed) {
  Rng rng(seed);
  Pairs p;
  for (std::size_t i = 0; i < n; ++i) {
    const Box o{rng.uniform(-50, 50),  rng.uniform(-50, 50),  -1.0F,
                rng.uniform(3.5, 5.0), rng.uniform(1.6, 2.0), 1.6F,
                rng.uniform(-3.1, 3.1)};
    p.a.push_back(o);
    p.b.push_back({o.x + rng.uniform(-0.8, 0.8), o.y + rng.uniform(-0.8, 0.8),
                   o.z + rng.uniform(-0.3, 0.3), o.l * rng.uniform(0.8, 1.2),
                   o.w * rng.uniform(0.8, 1.2), o.h, o.yaw + rng.uniform(-0.5, 0.5)});
  }
  return p;
}

template <float (*kIou)(const Box&, const Box&)>
void BM_IouPair(benchmark::State& state) {
  const Pairs p = make_pairs(4096, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kIou(p.a[i], p.b[i]));
    i = (i + 1) % p.a.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_IouPair<mixsup::geometry::iou_bev>)->Name("BM_IouBevPair");
BENCHMARK(BM_IouPair<mixsup::geometry::iou_3d>)->Name("BM_Iou3dPair");
BENCHMARK(BM_IouPair<mixsup::geometry::iou_bev_nearest>)->Name("BM_IouBevNearestPair");

// The same pairs with footprints made beforehand, as NMS and matrices do: the cost of the
// clipping alone.
void BM_IouBevFootprintPair(benchmark::State& state) {
  const Pairs p = make_pairs(4096, 1);
  std::vector<BevFootprint> fa;
  std::vector<BevFootprint> fb;
  for (std::size_t i = 0; i < p.a.size(); ++i) {
    fa.push_back(mixsup::geometry::bev_footprint(p.a[i]));
    fb.push_back(mixsup::geometry::bev_footprint(p.b[i]));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mixsup::geometry::iou(fa[i], fb[i]));
    i = (i + 1) % fa.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_IouBevFootprintPair);

// 4,096 x 64: candidates against a frame's ground truth, as evaluation and anchor matching do.
void BM_IouBevMatrix(benchmark::State& state) {
  const Candidates c = make_candidates(4096, 2);
  const Candidates gt = make_candidates(64, 3);
  std::vector<float> out(c.boxes.size() * gt.boxes.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(mixsup::geometry::iou_bev_matrix(c.boxes, gt.boxes, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * out.size()));
}
BENCHMARK(BM_IouBevMatrix)->Unit(benchmark::kMicrosecond);

void BM_AssignPointsToBoxes(benchmark::State& state) {
  const auto n_boxes = static_cast<std::size_t>(state.range(0));
  const std::vector<Point> cloud = make_cloud(120000, 4);
  const Candidates c = make_candidates(n_boxes, 5);
  std::vector<std::int32_t> owner(cloud.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mixsup::geometry::assign_points_to_boxes(cloud, c.boxes, Region::box3d, 0.0F, owner));
    benchmark::ClobberMemory();
  }
  // Items are point-box tests.
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size() * n_boxes));
}
BENCHMARK(BM_AssignPointsToBoxes)->Arg(64)->Arg(4096)->Unit(benchmark::kMillisecond);

void BM_CountPointsInBoxes(benchmark::State& state) {
  const auto n_boxes = static_cast<std::size_t>(state.range(0));
  const std::vector<Point> cloud = make_cloud(120000, 4);
  const Candidates c = make_candidates(n_boxes, 5);
  std::vector<std::int32_t> counts(n_boxes);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mixsup::geometry::count_points_in_boxes(cloud, c.boxes, Region::box3d, 0.0F, counts));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size() * n_boxes));
}
BENCHMARK(BM_CountPointsInBoxes)->Arg(64)->Arg(4096)->Unit(benchmark::kMillisecond);

template <bool kRotated>
void BM_Nms(benchmark::State& state) {
  const Candidates c = make_candidates(4096, 6);
  std::vector<std::int32_t> order(c.boxes.size());
  std::vector<BevFootprint> footprints(c.boxes.size());
  std::vector<std::int32_t> keep(c.boxes.size());
  const mixsup::geometry::NmsLimits limits{4096, 500};
  std::size_t kept = 0;
  for (auto _ : state) {
    const auto r = kRotated ? mixsup::geometry::nms_bev(c.boxes, c.scores, 0.1F, limits,
                                                        {order, footprints}, keep)
                            : mixsup::geometry::nms_circle(c.boxes, c.scores, 2.0F, limits,
                                                           {order, footprints}, keep);
    kept = r.kept;
    benchmark::DoNotOptimize(kept);
  }
  state.counters["kept"] = static_cast<double>(kept);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * c.boxes.size()));
}
BENCHMARK(BM_Nms<true>)->Name("BM_NmsRotated/4096")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Nms<false>)->Name("BM_NmsCircle/4096")->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "geometry");
}
