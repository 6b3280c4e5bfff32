#include "mixsup/runtime/latency_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::runtime {
namespace {

using H = LatencyHistogram;

// Built by the compiler: within a decade by repeated multiplication by 10^(1/32), each decade
// restarted from an exact power of ten so rounding never accumulates across decades.
constexpr std::array<std::uint64_t, H::kEdges> make_edges() {
  constexpr double kStep = 1.0746078283213174;  // 10^(1/32)
  std::array<std::uint64_t, H::kEdges> edges{};
  double decade = static_cast<double>(H::kLowestEdgeNs);
  for (int d = 0; d < H::kDecades; ++d) {
    double f = 1.0;
    for (int j = 0; j < H::kBucketsPerDecade; ++j) {
      edges[static_cast<std::size_t>(d * H::kBucketsPerDecade + j)] =
          static_cast<std::uint64_t>(decade * f + 0.5);
      f *= kStep;
    }
    decade *= 10.0;
  }
  edges[H::kEdges - 1] = static_cast<std::uint64_t>(decade + 0.5);
  return edges;
}

constexpr std::array<std::uint64_t, H::kEdges> kEdgeTable = make_edges();
static_assert(kEdgeTable[0] == 1'000 && kEdgeTable[32] == 10'000 &&
              kEdgeTable[H::kEdges - 1] == 10'000'000'000ULL);

}  // namespace

std::uint64_t LatencyHistogram::edge_ns(std::size_t k) noexcept {
  return kEdgeTable[std::min(k, kEdges - 1)];
}

std::size_t LatencyHistogram::bucket_of(std::uint64_t ns) noexcept {
  // First edge >= ns: bucket k holds (edges[k-1], edges[k]].
  return static_cast<std::size_t>(std::lower_bound(kEdgeTable.begin(), kEdgeTable.end(), ns) -
                                  kEdgeTable.begin());
}

void LatencyHistogram::record(std::uint64_t ns) noexcept {
  // One writer: plain load + store on relaxed atomics, no locked read-modify-write.
  std::atomic<std::uint64_t>& b = buckets_[bucket_of(ns)];
  b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  sum_ns_.store(sum_ns_.load(std::memory_order_relaxed) + ns, std::memory_order_relaxed);
  if (ns > max_ns_.load(std::memory_order_relaxed)) {
    max_ns_.store(ns, std::memory_order_relaxed);
  }
}

void LatencyHistogram::copy_buckets(Buckets& out, std::uint64_t& total) const noexcept {
  total = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    out[i] = buckets_[i].load(std::memory_order_relaxed);
    total += out[i];
  }
}

std::uint64_t LatencyHistogram::percentile_of(const Buckets& b, std::uint64_t total,
                                              std::uint64_t max_ns, double q) noexcept {
  if (total == 0) {
    return 0;
  }
  q = std::clamp(q, 0.0, 1.0);
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  rank = std::clamp<std::uint64_t>(rank, 1, total);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBuckets; ++i) {
    seen += b[i];
    if (seen >= rank) {
      // The bucket's upper edge bounds every value in it; the maximum bounds them all.
      return i + 1 == kBuckets ? max_ns : std::min(kEdgeTable[i], max_ns);
    }
  }
  return max_ns;
}

std::uint64_t LatencyHistogram::percentile(double q) const noexcept {
  Buckets b;
  std::uint64_t total = 0;
  copy_buckets(b, total);
  return percentile_of(b, total, max_ns_.load(std::memory_order_relaxed), q);
}

LatencySummary LatencyHistogram::summarize() const noexcept {
  Buckets b;
  std::uint64_t total = 0;
  copy_buckets(b, total);
  LatencySummary s;
  s.count = total;
  s.max_ns = max_ns_.load(std::memory_order_relaxed);
  s.p50_ns = percentile_of(b, total, s.max_ns, 0.50);
  s.p90_ns = percentile_of(b, total, s.max_ns, 0.90);
  s.p99_ns = percentile_of(b, total, s.max_ns, 0.99);
  const std::uint64_t n = count_.load(std::memory_order_relaxed);
  s.mean_ns = n == 0 ? 0.0
                     : static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) /
                           static_cast<double>(n);
  return s;
}

}  // namespace mixsup::runtime
