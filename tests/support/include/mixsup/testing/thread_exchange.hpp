#pragma once
// N ranks as threads of one process: the data-parallel split tested without MPI (and so in the
// sanitizer and cross builds, which may have none). allgather() waits for every rank as
// MPI_Allgather does; a rank that gives up (a test thread that caught an exception) or 60 s
// without the others make the waiting ranks throw instead of hanging the test.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/train/dist/gradient_exchange.hpp"

namespace mixsup::testing {

class ThreadGroup {
 public:
  explicit ThreadGroup(int size) : blocks_(static_cast<std::size_t>(size)) {
    for (int r = 0; r < size; ++r) {
      ranks_.push_back(std::make_unique<Rank>(*this, r));
    }
  }
  [[nodiscard]] train::dist::GradientExchange& rank(int r) {
    return *ranks_[static_cast<std::size_t>(r)];
  }
  void give_up() {
    const std::lock_guard lock(mutex_);
    broken_ = true;
    changed_.notify_all();
  }

 private:
  class Rank final : public train::dist::GradientExchange {
   public:
    Rank(ThreadGroup& g, int r) : group_(g), rank_(r) {}
    [[nodiscard]] int rank() const noexcept override { return rank_; }
    [[nodiscard]] int size() const noexcept override {
      return static_cast<int>(group_.blocks_.size());
    }
    void allgather(std::span<const std::byte> mine, std::span<std::byte> all) override {
      group_.allgather(rank_, mine, all);
    }

   private:
    ThreadGroup& group_;
    int rank_;
  };

  void allgather(int rank, std::span<const std::byte> mine, std::span<std::byte> all) {
    std::unique_lock lock(mutex_);
    if (all.size() != mine.size() * blocks_.size()) {
      throw std::runtime_error("thread group: block sizes differ");
    }
    blocks_[static_cast<std::size_t>(rank)].assign(mine.begin(), mine.end());
    const std::size_t my_round = round_;
    if (++arrived_ == blocks_.size()) {
      result_.clear();
      for (const std::vector<std::byte>& b : blocks_) {
        result_.insert(result_.end(), b.begin(), b.end());
      }
      arrived_ = 0;
      ++round_;
      changed_.notify_all();
    } else if (!changed_.wait_for(lock, std::chrono::seconds(60),
                                  [&] { return round_ != my_round || broken_; })) {
      throw std::runtime_error("thread group: rank " + std::to_string(rank) +
                               " waited 60 s for the others");
    }
    if (round_ == my_round) {
      throw std::runtime_error("thread group: another rank gave up");
    }
    if (result_.size() != all.size()) {
      throw std::runtime_error("thread group: ranks sent blocks of different sizes");
    }
    std::copy(result_.begin(), result_.end(), all.begin());
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::vector<std::byte>> blocks_;
  std::vector<std::byte> result_;
  std::size_t arrived_ = 0;
  std::size_t round_ = 0;
  bool broken_ = false;
  std::vector<std::unique_ptr<Rank>> ranks_;
};

}  // namespace mixsup::testing
