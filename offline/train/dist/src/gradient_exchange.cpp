#include "mixsup/train/dist/gradient_exchange.hpp"

#include <algorithm>
#include <string>

#include "mixsup/train/error.hpp"

namespace mixsup::train::dist {

void LocalExchange::allgather(std::span<const std::byte> mine, std::span<std::byte> all) {
  if (all.size() != mine.size()) {
    throw TrainError("gradient exchange: " + std::to_string(mine.size()) + " bytes into " +
                     std::to_string(all.size()));
  }
  std::copy(mine.begin(), mine.end(), all.begin());
}

ReplicaRange local_replicas(int replicas, int rank, int ranks) {
  if (ranks < 1 || rank < 0 || rank >= ranks || replicas < 1) {
    throw TrainError("train: rank " + std::to_string(rank) + " of " + std::to_string(ranks) +
                     " processes with " + std::to_string(replicas) + " replicas");
  }
  if (replicas % ranks != 0) {
    throw TrainError("train: " + std::to_string(replicas) + " replicas cannot be split over " +
                     std::to_string(ranks) +
                     " processes; --replicas must be a multiple of the process count (mpirun -np)");
  }
  const int per_rank = replicas / ranks;
  return {.first = rank * per_rank, .count = per_rank};
}

void require_same(GradientExchange& exchange, std::string_view what, std::string_view value) {
  // FNV-1a: the same 64 bits on every host, unlike std::hash.
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : value) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
  }
  const std::vector<std::uint64_t> all = allgather(exchange, std::span<const std::uint64_t>(&h, 1));
  for (std::size_t r = 1; r < all.size(); ++r) {
    if (all[r] != all[0]) {
      throw TrainError("train: " + std::string(what) + " differs between ranks: rank " +
                       std::to_string(r) + "'s is not rank 0's");
    }
  }
}

}  // namespace mixsup::train::dist
