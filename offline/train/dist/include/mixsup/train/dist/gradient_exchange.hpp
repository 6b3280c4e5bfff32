#pragma once
// How the data-parallel trainer shares its replicas between processes. The trainer and the
// training loop see only this interface; MPI stays in world.hpp's library, so nothing that
// trains includes mpi.h and a build without MPI trains as one process, as before.
//
// Rank k of N runs replicas [k R / N, (k + 1) R / N) of the R a batch is split into. The trainer
// sums the replicas' gradients in replica order 0, 1, ..., R - 1 as floats, and float addition
// is not associative, so an MPI_Allreduce(SUM) (whose association depends on the algorithm MPI
// picks for N and the message size) would not reproduce the one-process numbers. Every rank
// therefore gathers every replica's gradients (allgather, in rank order) and sums them itself in
// replica order: the same bits as one process with R replicas, for any N.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mixsup::train::dist {

class GradientExchange {
 public:
  GradientExchange() = default;
  virtual ~GradientExchange() = default;
  GradientExchange(const GradientExchange&) = delete;
  GradientExchange& operator=(const GradientExchange&) = delete;

  [[nodiscard]] virtual int rank() const noexcept = 0;
  [[nodiscard]] virtual int size() const noexcept = 0;
  // Collective: every rank calls it, in the same order, with a block of the same size; `all`
  // (size() blocks) gets every rank's block in rank order. Throws TrainError on a size mismatch.
  virtual void allgather(std::span<const std::byte> mine, std::span<std::byte> all) = 0;
};

// This process alone: rank 0 of 1.
class LocalExchange final : public GradientExchange {
 public:
  [[nodiscard]] int rank() const noexcept override { return 0; }
  [[nodiscard]] int size() const noexcept override { return 1; }
  void allgather(std::span<const std::byte> mine, std::span<std::byte> all) override;
};

struct ReplicaRange {
  int first = 0;
  int count = 0;
};

// The replicas rank `rank` of `ranks` runs. Throws TrainError unless `ranks` divides `replicas`
// (an uneven split would give ranks different work and no longer match one process's batch).
[[nodiscard]] ReplicaRange local_replicas(int replicas, int rank, int ranks);

// Every rank's values, in rank order (trivially copyable T only).
template <typename T>
[[nodiscard]] std::vector<T> allgather(GradientExchange& exchange, std::span<const T> mine) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> all(mine.size() * static_cast<std::size_t>(exchange.size()));
  exchange.allgather(std::as_bytes(mine), std::as_writable_bytes(std::span<T>(all)));
  return all;
}

// Throws TrainError("<what> differs between ranks: rank k ...") on every rank unless all ranks
// pass the same value: options that differ between ranks would make them disagree on the number
// of steps and leave one waiting in a collective for ever.
void require_same(GradientExchange& exchange, std::string_view what, std::string_view value);

}  // namespace mixsup::train::dist
