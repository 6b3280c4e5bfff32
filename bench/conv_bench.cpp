// GFLOP/s of every convolution shape of the default CenterPoint-pillar detector (docs/design.md,
// "Facts the design rests on": 3 blocks of 32/64/128 channels on a 256 x 256 canvas with stride-2
// downsampling, 3 upsamplers, a shared 3x3 head and 5 two-conv heads at full resolution), each next
// to a plain Eigen GEMM of the size of its im2col product (M = out_c, K = k*k*in_c, N = output
// pixels; for the transposed convolutions M = s*s*out_c, K = in_c, N = input pixels), one thread;
// then the same with 2 threads, each taking half of the output rows (convolution) or half of the
// columns (GEMM) on its own std::thread. Ends with a table of the ratio conv / GEMM.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/conv.hpp"

namespace {

using mixsup::nn::AlignedBuffer;
using mixsup::nn::ConstTensor;
using mixsup::nn::Shape;
using mixsup::nn::Status;
using mixsup::nn::Tensor;

struct ConvShape {
  const char* name;
  bool transposed;
  int kernel;  // == stride when transposed
  int stride;
  int pad;
  std::ptrdiff_t in_c, out_c, h, w;  // input size
  int count;                         // how many layers of the detector have this shape
};

// The default detector's layers, in order. 97 % of its FLOPs are 3x3 convolutions.
const std::vector<ConvShape> kShapes = {
    {"block1 3x3 32>32 @256", false, 3, 1, 1, 32, 32, 256, 256, 1},
    {"block2 3x3/2 32>64 @256", false, 3, 2, 1, 32, 64, 256, 256, 1},
    {"block2 3x3 64>64 @128", false, 3, 1, 1, 64, 64, 128, 128, 1},
    {"block3 3x3/2 64>128 @128", false, 3, 2, 1, 64, 128, 128, 128, 1},
    {"block3 3x3 128>128 @64", false, 3, 1, 1, 128, 128, 64, 64, 1},
    {"up1 1x1 32>32 @256", false, 1, 1, 0, 32, 32, 256, 256, 1},
    {"up2 deconv2 64>32 @128", true, 2, 2, 0, 64, 32, 128, 128, 1},
    {"up3 deconv4 128>32 @64", true, 4, 4, 0, 128, 32, 64, 64, 1},
    {"shared 3x3 96>32 @256", false, 3, 1, 1, 96, 32, 256, 256, 1},
    {"head 3x3 32>32 @256", false, 3, 1, 1, 32, 32, 256, 256, 5},
    {"head 1x1 32>3 @256", false, 1, 1, 0, 32, 3, 256, 256, 1},  // heatmap; the others are smaller
};

struct Gemm {
  std::ptrdiff_t m, k, n;
};

Shape output_shape(const ConvShape& s) {
  if (s.transposed) {
    return {1, s.h * s.stride, s.w * s.stride, s.out_c};
  }
  return {1, (s.h + 2 * s.pad - s.kernel) / s.stride + 1,
          (s.w + 2 * s.pad - s.kernel) / s.stride + 1, s.out_c};
}

Gemm gemm_of(const ConvShape& s) {
  if (s.transposed) {
    return {s.stride * s.stride * s.out_c, s.in_c, s.h * s.w};
  }
  const Shape o = output_shape(s);
  return {s.out_c, s.kernel * s.kernel * s.in_c, o.h * o.w};
}

double flops(const Gemm& g) {
  return 2.0 * static_cast<double>(g.m * g.k * g.n);
}

void fill(std::span<float> v, std::uint32_t seed) {
  std::mt19937 gen(seed);
  for (float& x : v) {
    x = static_cast<float>(static_cast<double>(gen() >> 8) / (1U << 24) - 0.5);
  }
}

// GFLOP/s of each final run (the runs with the largest iteration count) by benchmark name.
struct Sample {
  std::int64_t iterations;
  double gflops;
};
std::map<std::string, std::vector<Sample>>& samples() {
  static std::map<std::string, std::vector<Sample>> s;
  return s;
}

double seconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One-thread figures use this thread's CPU time: the 2-core host is shared, and wall time
// also counts the time other processes hold the core. Two-thread figures can only use wall
// time, so they are the noisier ones.
template <typename F>
void timed(benchmark::State& state, const std::string& key, double flop, bool wall, F&& body) {
  const clockid_t clock = wall ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
  const double t0 = seconds(clock);
  for (auto _ : state) {
    body();
  }
  const double sec = seconds(clock) - t0;
  const auto it = static_cast<std::int64_t>(state.iterations());
  samples()[key].push_back({it, flop * static_cast<double>(it) / sec * 1e-9});
  state.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetItemsProcessed(static_cast<std::int64_t>(flop) * it);
}

double median_gflops(const std::string& key) {
  const auto found = samples().find(key);
  if (found == samples().end() || found->second.empty()) {
    return 0.0;
  }
  std::int64_t most = 0;
  for (const Sample& s : found->second) {
    most = std::max(most, s.iterations);
  }
  std::vector<double> v;
  for (const Sample& s : found->second) {
    if (s.iterations == most) {
      v.push_back(s.gflops);
    }
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct ConvSetup {
  Shape in;
  Shape out;
  AlignedBuffer x, w, b, y, scratch_a, scratch_b;
};

using mixsup::nn::GemmOrientation;

ConvSetup setup(const ConvShape& s, std::ptrdiff_t block_pixels = 0,
                GemmOrientation orientation = GemmOrientation::automatic) {
  ConvSetup c;
  c.in = {1, s.h, s.w, s.in_c};
  mixsup::nn::LayerPlan plan;
  if (s.transposed) {
    plan =
        mixsup::nn::plan_conv_transpose2d({s.stride, mixsup::nn::Activation::relu}, c.in, s.out_c);
  } else {
    plan = mixsup::nn::plan_conv2d(
        {s.kernel, s.stride, s.pad, mixsup::nn::Activation::relu, block_pixels, orientation}, c.in,
        s.out_c);
  }
  c.out = plan.output;
  c.x = AlignedBuffer(c.in.size());
  c.w = AlignedBuffer(static_cast<std::size_t>(s.kernel * s.kernel * s.in_c * s.out_c));
  c.b = AlignedBuffer(static_cast<std::size_t>(s.out_c));
  c.y = AlignedBuffer(c.out.size());
  c.scratch_a = AlignedBuffer(plan.scratch_floats);
  c.scratch_b = AlignedBuffer(plan.scratch_floats);
  fill(c.x.span(), 1);
  fill(c.w.span(), 2);
  fill(c.b.span(), 3);
  return c;
}

ConstTensor cview(const AlignedBuffer& b, Shape s) {
  ConstTensor t;
  (void)mixsup::nn::make_view(b.span(), s, t);
  return t;
}
Tensor view(AlignedBuffer& b, Shape s) {
  Tensor t;
  (void)mixsup::nn::make_view(b.span(), s, t);
  return t;
}

void run_conv(const ConvShape& s, ConvSetup& c, std::span<float> scratch, std::ptrdiff_t row0,
              std::ptrdiff_t row1, std::ptrdiff_t block_pixels = 0,
              GemmOrientation orientation = GemmOrientation::automatic) {
  const mixsup::nn::ConvWeights weights{c.w.span(), c.b.span()};
  Status st = Status::ok;
  if (s.transposed) {
    st = mixsup::nn::conv_transpose2d({s.stride, mixsup::nn::Activation::relu}, cview(c.x, c.in),
                                      weights, view(c.y, c.out), scratch);
  } else {
    st = mixsup::nn::conv2d_rows(
        {s.kernel, s.stride, s.pad, mixsup::nn::Activation::relu, block_pixels, orientation},
        cview(c.x, c.in), weights, view(c.y, c.out), scratch, row0, row1);
  }
  if (st != Status::ok) {
    std::fprintf(stderr, "%s: %s\n", s.name, mixsup::nn::describe(st).data());
    std::abort();
  }
}

void BM_Conv(benchmark::State& state, const ConvShape& s, int threads) {
  ConvSetup c = setup(s);
  const double flop = flops(gemm_of(s));
  const std::string key = std::string(s.name) + (threads == 2 ? " conv2" : " conv1");
  if (threads == 1) {
    timed(state, key, flop, threads == 2, [&] {
      run_conv(s, c, c.scratch_a.span(), 0, c.out.h);
      benchmark::DoNotOptimize(c.y.data());
    });
    return;
  }
  const std::ptrdiff_t half = c.out.h / 2;
  timed(state, key, flop, threads == 2, [&] {
    std::thread t([&] { run_conv(s, c, c.scratch_b.span(), half, c.out.h); });
    run_conv(s, c, c.scratch_a.span(), 0, half);
    t.join();
    benchmark::DoNotOptimize(c.y.data());
  });
}

void BM_Gemm(benchmark::State& state, const ConvShape& s, int threads) {
  const Gemm g = gemm_of(s);
  Eigen::MatrixXf a(g.m, g.k);
  Eigen::MatrixXf b(g.k, g.n);
  Eigen::MatrixXf out(g.m, g.n);
  fill({a.data(), static_cast<std::size_t>(a.size())}, 4);
  fill({b.data(), static_cast<std::size_t>(b.size())}, 5);
  const std::string key = std::string(s.name) + (threads == 2 ? " gemm2" : " gemm1");
  if (threads == 1) {
    timed(state, key, flops(g), threads == 2, [&] {
      out.noalias() = a * b;
      benchmark::DoNotOptimize(out.data());
    });
    return;
  }
  const std::ptrdiff_t half = g.n / 2;
  timed(state, key, flops(g), threads == 2, [&] {
    std::thread t([&] { out.rightCols(g.n - half).noalias() = a * b.rightCols(g.n - half); });
    out.leftCols(half).noalias() = a * b.leftCols(half);
    t.join();
    benchmark::DoNotOptimize(out.data());
  });
}

// Pixels per im2col block, for the comment in conv.cpp that picks the default.
void BM_ConvBlock(benchmark::State& state) {
  const ConvShape& s = kShapes[2];
  const std::ptrdiff_t block = state.range(0);
  ConvSetup c = setup(s, block);
  timed(state, "block " + std::to_string(block), flops(gemm_of(s)), false,
        [&] { run_conv(s, c, c.scratch_a.span(), 0, c.out.h, block); });
}

// Both GEMM orientations of each convolution, for the choice conv.cpp makes per shape.
void BM_ConvOrientation(benchmark::State& state, const ConvShape& s, GemmOrientation orientation) {
  ConvSetup c = setup(s, 0, orientation);
  const std::string key =
      std::string(s.name) + (orientation == GemmOrientation::pixels ? " pixels" : " channels");
  timed(state, key, flops(gemm_of(s)), false, [&] {
    run_conv(s, c, c.scratch_a.span(), 0, c.out.h, 0, orientation);
    benchmark::DoNotOptimize(c.y.data());
  });
}

void print_ratio_table() {
  std::printf("\n## conv / GEMM of the same size (GFLOP/s, medians)\n\n");
  std::printf(
      "| layer | x | M x K x N | GFLOP | conv 1T | GEMM 1T | ratio | conv 2T | GEMM 2T "
      "| ratio |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  double total = 0.0;
  double total_3x3 = 0.0;
  double time_conv = 0.0;
  for (const ConvShape& s : kShapes) {
    const Gemm g = gemm_of(s);
    const double gf = flops(g) * 1e-9;
    total += gf * s.count;
    total_3x3 += s.kernel == 3 && !s.transposed ? gf * s.count : 0.0;
    const std::string n = s.name;
    const double c1 = median_gflops(n + " conv1");
    const double g1 = median_gflops(n + " gemm1");
    const double c2 = median_gflops(n + " conv2");
    const double g2 = median_gflops(n + " gemm2");
    time_conv += c1 > 0.0 ? gf * s.count / c1 : 0.0;
    char two[64] = "| | | ";
    if (c2 > 0.0 && g2 > 0.0) {
      std::snprintf(two, sizeof two, "| %.1f | %.1f | %.2f ", c2, g2, c2 / g2);
    }
    std::printf("| %s | %d | %td x %td x %td | %.3f | %.1f | %.1f | %.2f %s|\n", s.name, s.count,
                g.m, g.k, g.n, gf, c1, g1, g1 > 0.0 ? c1 / g1 : 0.0, two);
  }
  std::printf(
      "\nnetwork: %.2f GFLOP in these layers, %.1f %% in 3x3 convolutions; "
      "one thread: %.1f ms of convolution per frame\n",
      total, 100.0 * total_3x3 / total, 1e3 * time_conv);
  const std::vector<int> blocks = {64, 128, 256, 512, 1024, 2048, 4096};
  std::printf("\nGEMM orientation (GFLOP/s, one thread): channels | pixels\n");
  for (const ConvShape& s : kShapes) {
    const double ch = median_gflops(std::string(s.name) + " channels");
    const double px = median_gflops(std::string(s.name) + " pixels");
    if (ch > 0.0 && px > 0.0) {
      std::printf("  %s: %.1f | %.1f\n", s.name, ch, px);
    }
  }
  std::printf("\nim2col block sweep (%s):", kShapes[2].name);
  for (const int b : blocks) {
    const double v = median_gflops("block " + std::to_string(b));
    if (v > 0.0) {
      std::printf(" %d px %.1f |", b, v);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  for (const ConvShape& s : kShapes) {
    benchmark::RegisterBenchmark((std::string("BM_Conv/") + s.name).c_str(), BM_Conv, s, 1)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("BM_Gemm/") + s.name).c_str(), BM_Gemm, s, 1)
        ->Unit(benchmark::kMillisecond);
  }
  for (const ConvShape& s : kShapes) {
    if (s.transposed) {
      continue;  // one GEMM per output row: no row bands to split yet
    }
    benchmark::RegisterBenchmark((std::string("BM_Conv2T/") + s.name).c_str(), BM_Conv, s, 2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("BM_Gemm2T/") + s.name).c_str(), BM_Gemm, s, 2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  for (const std::size_t i : {0U, 2U, 4U}) {  // 32, 64 and 128 channels
    const ConvShape& s = kShapes[i];
    for (const GemmOrientation o : {GemmOrientation::channels, GemmOrientation::pixels}) {
      benchmark::RegisterBenchmark(
          (std::string(o == GemmOrientation::pixels ? "BM_ConvPixels/" : "BM_ConvChannels/") +
           s.name)
              .c_str(),
          BM_ConvOrientation, s, o)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("BM_ConvBlock", BM_ConvBlock)
      ->RangeMultiplier(2)
      ->Range(64, 4096)
      ->Unit(benchmark::kMillisecond);
  const int rc = mixsup::bench::run_and_print_table(argc, argv, "conv_bench");
  print_ratio_table();
  return rc;
}
