// The world of a build with MPI: MPI_COMM_WORLD when mpirun started this process.

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <mpi.h>
#include <string>

#include "mixsup/train/dist/world.hpp"
#include "mixsup/train/error.hpp"

#include "launcher.hpp"

namespace mixsup::train::dist {
namespace {

class MpiExchange final : public GradientExchange {
 public:
  MpiExchange() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  [[nodiscard]] int rank() const noexcept override { return rank_; }
  [[nodiscard]] int size() const noexcept override { return size_; }

  // MPI_Allgather, not MPI_Allreduce: see gradient_exchange.hpp (the sum must keep the one
  // process's replica order for any N). MPI's default error handler aborts the whole job on a
  // communication error, so a dead peer ends the run instead of hanging it.
  void allgather(std::span<const std::byte> mine, std::span<std::byte> all) override {
    if (all.size() != mine.size() * static_cast<std::size_t>(size_)) {
      throw TrainError("gradient exchange: " + std::to_string(mine.size()) +
                       " bytes per rank into " + std::to_string(all.size()) + " for " +
                       std::to_string(size_) + " ranks");
    }
    if (mine.size() > static_cast<std::size_t>(INT_MAX)) {
      throw TrainError("gradient exchange: a block of " + std::to_string(mine.size()) +
                       " bytes is over MPI's int count");
    }
    const int count = static_cast<int>(mine.size());
    MPI_Allgather(mine.data(), count, MPI_BYTE, all.data(), count, MPI_BYTE, MPI_COMM_WORLD);
  }

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace

World::World() {
  if (detail::launched_size() < 1) {
    exchange_ = std::make_unique<LocalExchange>();
    return;
  }
  // Only the calling thread talks to MPI: replicas and batch preparation run on worker threads
  // that are joined before every exchange.
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  mpi_ = true;
  exchange_ = std::make_unique<MpiExchange>();
}

World::~World() {
  if (mpi_) {
    MPI_Finalize();
  }
}

void World::abort(std::string_view who, std::string_view message) const {
  if (!mpi_) {
    std::fprintf(stderr, "%.*s: error: %.*s\n", static_cast<int>(who.size()), who.data(),
                 static_cast<int>(message.size()), message.data());
    std::exit(1);
  }
  std::fprintf(stderr, "%.*s: rank %d of %d: error: %.*s\n", static_cast<int>(who.size()),
               who.data(), rank(), size(), static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::exit(1);  // MPI_Abort does not return; this tells the compiler so
}

bool World::built_with_mpi() noexcept {
  return true;
}

}  // namespace mixsup::train::dist
