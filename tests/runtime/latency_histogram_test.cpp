#include "mixsup/runtime/latency_histogram.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/runtime/runtime_stats.hpp"

#include "stress.hpp"

namespace mixsup::runtime {
namespace {

constexpr double kRatio = 1.0746078283213174;  // 10^(1/32): one bucket

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Log-uniform latencies from lo to hi nanoseconds.
std::vector<std::uint64_t> latencies(std::size_t n, double lo, double hi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) {
    x = static_cast<std::uint64_t>(std::exp(std::log(lo) + uniform01(rng) * std::log(hi / lo)));
  }
  return v;
}

std::uint64_t nearest_rank(const std::vector<std::uint64_t>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

TEST(LatencyHistogramTest, BucketEdgesAreLogSpacedFromOneMicrosecondToTenSeconds) {
  using H = LatencyHistogram;
  EXPECT_EQ(H::edge_ns(0), 1'000U);
  EXPECT_EQ(H::edge_ns(32), 10'000U);
  EXPECT_EQ(H::edge_ns(H::kEdges - 1), 10'000'000'000U);
  for (std::size_t k = 1; k < H::kEdges; ++k) {
    const double r = static_cast<double>(H::edge_ns(k)) / static_cast<double>(H::edge_ns(k - 1));
    ASSERT_NEAR(r, kRatio, 1e-3) << k;
  }
  EXPECT_EQ(H::bucket_of(0), 0U);
  EXPECT_EQ(H::bucket_of(1'000), 0U);
  EXPECT_EQ(H::bucket_of(1'001), 1U);
  EXPECT_EQ(H::bucket_of(10'000'000'000ULL), H::kEdges - 1);
  EXPECT_EQ(H::bucket_of(10'000'000'001ULL), H::kEdges);
  EXPECT_EQ(H::bucket_of(~0ULL), H::kBuckets - 1);
}

TEST(LatencyHistogramTest, EmptyHistogramSummarizesToZero) {
  LatencyHistogram h;
  const LatencySummary s = h.summarize();
  EXPECT_EQ(s.count, 0U);
  EXPECT_EQ(s.p50_ns, 0U);
  EXPECT_EQ(s.max_ns, 0U);
  EXPECT_EQ(s.mean_ns, 0.0);
}

// Percentiles against a sorted-array reference, over the whole range including values below
// 1 us and above 10 s.
TEST(LatencyHistogramTest, PercentilesMatchASortedReferenceWithinOneBucket) {
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    auto values = latencies(20'000, 300.0, 3e10, seed);
    LatencyHistogram h;
    double sum = 0.0;
    for (std::uint64_t v : values) {
      h.record(v);
      sum += static_cast<double>(v);
    }
    std::sort(values.begin(), values.end());
    for (double q : {0.001, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
      const std::uint64_t want = nearest_rank(values, q);
      const std::uint64_t got = h.percentile(q);
      EXPECT_GE(got, want) << "q " << q << " seed " << seed;
      EXPECT_LE(got, values.back());
      if (want > 10'000'000'000ULL) {
        EXPECT_EQ(got, values.back());
      } else {
        EXPECT_LE(static_cast<double>(got),
                  std::max(1000.0, static_cast<double>(want) * kRatio * 1.001))
            << "q " << q << " seed " << seed;
      }
    }
    const LatencySummary s = h.summarize();
    EXPECT_EQ(s.count, values.size());
    EXPECT_EQ(s.max_ns, values.back());
    EXPECT_EQ(s.p50_ns, h.percentile(0.5));
    EXPECT_EQ(s.p99_ns, h.percentile(0.99));
    EXPECT_NEAR(s.mean_ns, sum / static_cast<double>(values.size()), 1e-9 * s.mean_ns);
  }
}

TEST(LatencyHistogramTest, ANarrowDistributionIsResolvedToOneBucket) {
  LatencyHistogram h;
  for (int i = 0; i < 1000; ++i) {
    h.record(5'000'000 + static_cast<std::uint64_t>(i));  // 5.000 .. 5.001 ms
  }
  h.record(40'000'000);  // one 40 ms outlier: p99 must not see it, max must
  const LatencySummary s = h.summarize();
  EXPECT_GE(s.p50_ns, 5'000'500U);
  EXPECT_LE(static_cast<double>(s.p99_ns), 5'001'000.0 * kRatio);
  EXPECT_EQ(s.max_ns, 40'000'000U);
  h.record_span(100, 50);  // a clock step backwards records 0, not 2^64 - 50
  EXPECT_EQ(h.summarize().max_ns, 40'000'000U);
}

TEST(LatencyHistogramTest, ReadableWhileAnotherThreadRecords) {
  MIXSUP_REQUIRE_THREADS();
  LatencyHistogram h;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 0; i < 200'000; ++i) {
      h.record(1'000 + (i % 1'000) * 1'000);
    }
    done.store(true);
  });
  std::uint64_t last_count = 0;
  bool monotone = true;
  while (!done.load()) {
    const LatencySummary s = h.summarize();
    monotone = monotone && s.count >= last_count && s.p50_ns <= s.max_ns;
    last_count = s.count;
  }
  writer.join();
  EXPECT_TRUE(monotone);
  EXPECT_EQ(h.summarize().count, 200'000U);
  EXPECT_EQ(h.summarize().max_ns, 1'000'000U);
}

TEST(RuntimeStatsTest, SnapshotAndReportCarryEveryCounter) {
  RuntimeStats stats;
  stats.frames.submitted.add(10);
  stats.frames.taken.add(6);
  stats.frames.dropped_queue_full.add(3);
  stats.frames.dropped_stale.add(1);
  stats.frames.items_truncated.add(1234);
  stats.detections.submitted.add(6);
  stats.frames_processed.add(5);
  stats.frames_invalid.add(1);
  stats.points_nan_inf.add(77);
  stats.points_out_of_range.add(88);
  for (int i = 1; i <= 100; ++i) {
    stats.stage(Stage::network).record(static_cast<std::uint64_t>(i) * 100'000);  // to 10 ms
  }
  const Snapshot s = snapshot(stats);
  EXPECT_EQ(s.frames.dropped(), 4U);
  EXPECT_EQ(s.points_over_capacity, 1234U);
  EXPECT_EQ(s.latency[static_cast<std::size_t>(Stage::network)].count, 100U);
  EXPECT_EQ(s.latency[static_cast<std::size_t>(Stage::network)].max_ns, 10'000'000U);
  EXPECT_EQ(s.latency[static_cast<std::size_t>(Stage::decode)].count, 0U);

  const std::string text = format(s);
  for (const char* needle :
       {"submitted 10", "taken 6", "queue_full 3", "stale 1", "truncated items 1234",
        "processed  5", "invalid 1", "nan/inf 77", "out of range 88", "over capacity 1234",
        "network", "10.000", "end_to_end"}) {
    EXPECT_NE(text.find(needle), std::string::npos) << needle << " missing in\n" << text;
  }
}

}  // namespace
}  // namespace mixsup::runtime
