#pragma once
// The processes of one training run. Started by mpirun (OpenMPI's OMPI_COMM_WORLD_SIZE, or the
// PMI_SIZE / PMIX_RANK of other launchers) in a build with MPI (MIXSUP_MPI): MPI's world, one
// rank per process. Otherwise this process alone, and MPI is never initialised: a plain
// `mixsup train` neither needs nor starts an MPI runtime.

#include <memory>
#include <string_view>

#include "mixsup/train/dist/gradient_exchange.hpp"

namespace mixsup::train::dist {

class World {
 public:
  // Throws std::runtime_error when started by mpirun with several processes in a build without
  // MPI: each process would train alone and they would overwrite each other's run folder.
  World();
  ~World();  // MPI_Finalize
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  [[nodiscard]] int rank() const noexcept { return exchange_->rank(); }
  [[nodiscard]] int size() const noexcept { return exchange_->size(); }
  [[nodiscard]] GradientExchange& exchange() noexcept { return *exchange_; }

  // Prints "<who>: rank k of N: error: <message>" to stderr and ends every process of the run
  // with exit code 1 (MPI_Abort): the other ranks may be waiting in a collective this rank will
  // never join. Alone it prints the same without the rank and exits.
  [[noreturn]] void abort(std::string_view who, std::string_view message) const;

  [[nodiscard]] static bool built_with_mpi() noexcept;

 private:
  std::unique_ptr<GradientExchange> exchange_;
  bool mpi_ = false;
};

}  // namespace mixsup::train::dist
