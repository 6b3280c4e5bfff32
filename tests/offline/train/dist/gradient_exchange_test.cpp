#include "mixsup/train/dist/gradient_exchange.hpp"

#include <cstdint>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/testing/thread_exchange.hpp"
#include "mixsup/testing/threads.hpp"
#include "mixsup/train/error.hpp"

namespace mixsup::train::dist {
namespace {

TEST(LocalReplicas, SplitsTheReplicasInRankOrder) {
  EXPECT_EQ(local_replicas(4, 0, 2).first, 0);
  EXPECT_EQ(local_replicas(4, 0, 2).count, 2);
  EXPECT_EQ(local_replicas(4, 1, 2).first, 2);
  EXPECT_EQ(local_replicas(6, 2, 3).first, 4);
  EXPECT_EQ(local_replicas(6, 2, 3).count, 2);
  EXPECT_EQ(local_replicas(2, 0, 1).count, 2);
}

TEST(LocalReplicas, RefusesAnUnevenSplit) {
  try {
    (void)local_replicas(3, 0, 2);
    FAIL() << "3 replicas were split over 2 ranks";
  } catch (const TrainError& e) {
    EXPECT_NE(std::string(e.what()).find("multiple of the process count"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)local_replicas(2, 2, 2), TrainError);  // no rank 2 of 2
  EXPECT_THROW((void)local_replicas(1, 0, 2), TrainError);  // fewer replicas than ranks
}

TEST(LocalExchange, GivesBackTheBlock) {
  LocalExchange ex;
  const std::vector<double> mine = {1.5, -2.0};
  EXPECT_EQ(allgather(ex, std::span<const double>(mine)), mine);
  std::vector<std::byte> wrong(3);
  EXPECT_THROW(ex.allgather(std::as_bytes(std::span<const double>(mine)), wrong), TrainError);
}

// Runs fn(rank) on `ranks` threads over one ThreadGroup; the exceptions, by rank.
template <typename Fn>
std::vector<std::exception_ptr> on_ranks(int ranks, const Fn& fn) {
  testing::ThreadGroup group(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      try {
        fn(group.rank(r));
      } catch (...) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
        group.give_up();
      }
    });
  }
  for (std::thread& t : threads) {
    t.join();
  }
  return errors;
}

TEST(ThreadGroupExchange, GathersInRankOrder) {
  MIXSUP_REQUIRE_THREADS();
  std::vector<std::vector<std::int32_t>> got(3);
  const auto errors = on_ranks(3, [&](GradientExchange& ex) {
    for (int round = 0; round < 20; ++round) {  // rounds back to back must not mix
      const std::vector<std::int32_t> mine = {ex.rank(), round};
      got[static_cast<std::size_t>(ex.rank())] = allgather(ex, std::span<const std::int32_t>(mine));
    }
  });
  for (const std::exception_ptr& e : errors) {
    EXPECT_FALSE(e);
  }
  for (const std::vector<std::int32_t>& g : got) {
    EXPECT_EQ(g, (std::vector<std::int32_t>{0, 19, 1, 19, 2, 19}));
  }
}

TEST(RequireSame, ThrowsOnEveryRankWhenOneDiffers) {
  MIXSUP_REQUIRE_THREADS();
  const auto same = on_ranks(2, [](GradientExchange& ex) { require_same(ex, "x", "abc"); });
  EXPECT_FALSE(same[0]);
  EXPECT_FALSE(same[1]);
  const auto differ = on_ranks(2, [](GradientExchange& ex) {
    require_same(ex, "the options", ex.rank() == 0 ? "abc" : "abd");
  });
  for (const std::exception_ptr& e : differ) {
    ASSERT_TRUE(e);
    try {
      std::rethrow_exception(e);
    } catch (const TrainError& t) {
      EXPECT_NE(std::string(t.what()).find("the options differs between ranks: rank 1"),
                std::string::npos)
          << t.what();
    }
  }
}

}  // namespace
}  // namespace mixsup::train::dist
