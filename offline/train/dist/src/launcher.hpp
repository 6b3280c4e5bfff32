#pragma once
// The process count a launcher (mpirun and friends) announced in the environment; 0 when this
// process was not started by one.

#include <cstdlib>
#include <string>

namespace mixsup::train::dist::detail {

inline int launched_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') {
      return std::atoi(v);
    }
  }
  // PMIx launchers (OpenMPI 5, Slurm's srun --mpi=pmix) always set the rank, not always a size.
  return std::getenv("PMIX_RANK") != nullptr ? 1 : 0;
}

}  // namespace mixsup::train::dist::detail
