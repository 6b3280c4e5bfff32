#pragma once
// Fixed-bucket latency histogram: 32 log-spaced buckets per decade from 1 us to 10 s, one
// bucket below (<= 1 us) and one above (> 10 s), plus the exact count, sum and maximum. Recording
// is a binary search over a constant table and three relaxed stores: no allocation, no lock,
// no libm. Percentiles come from the buckets:
//
//   resolution: a reported percentile P of true value v (nearest rank) satisfies
//   v <= P <= v * 10^(1/32) (+7.5 %) for v in (1 us, 10 s]; P <= 1 us for v <= 1 us;
//   P is never above the exact maximum, and is the exact maximum for v > 10 s.
//
// One thread records (the stage that owns it); any thread may summarize() at any time and sees
// a recent, possibly slightly torn (bucket counts vs. count) view.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace mixsup::runtime {

struct LatencySummary {
  std::uint64_t count = 0;
  std::uint64_t p50_ns = 0;
  std::uint64_t p90_ns = 0;
  std::uint64_t p99_ns = 0;
  std::uint64_t max_ns = 0;
  double mean_ns = 0.0;
};

class LatencyHistogram {
 public:
  static constexpr int kBucketsPerDecade = 32;
  static constexpr int kDecades = 7;  // 1 us .. 10 s
  static constexpr std::uint64_t kLowestEdgeNs = 1'000;
  // edges[k] = 1 us * 10^(k / 32), k = 0 .. 224; bucket 0 is [0, edges[0]], bucket k is
  // (edges[k-1], edges[k]], bucket 225 is above edges[224] = 10 s.
  static constexpr std::size_t kEdges = kBucketsPerDecade * kDecades + 1;
  static constexpr std::size_t kBuckets = kEdges + 1;

  void record(std::uint64_t ns) noexcept;
  // Records end - start of steady-clock nanosecond stamps; a negative span records 0.
  void record_span(std::int64_t start_ns, std::int64_t end_ns) noexcept {
    record(end_ns > start_ns ? static_cast<std::uint64_t>(end_ns - start_ns) : 0U);
  }

  [[nodiscard]] LatencySummary summarize() const noexcept;
  // Nearest-rank percentile, q in (0, 1], from the buckets (see the resolution above).
  [[nodiscard]] std::uint64_t percentile(double q) const noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept {
    return count_.load(std::memory_order_relaxed);
  }

  [[nodiscard]] static std::uint64_t edge_ns(std::size_t k) noexcept;
  [[nodiscard]] static std::size_t bucket_of(std::uint64_t ns) noexcept;

 private:
  using Buckets = std::array<std::uint64_t, kBuckets>;
  void copy_buckets(Buckets& out, std::uint64_t& total) const noexcept;
  [[nodiscard]] static std::uint64_t percentile_of(const Buckets& b, std::uint64_t total,
                                                   std::uint64_t max_ns, double q) noexcept;

  std::array<std::atomic<std::uint64_t>, kBuckets> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
  std::atomic<std::uint64_t> max_ns_{0};
};

}  // namespace mixsup::runtime
