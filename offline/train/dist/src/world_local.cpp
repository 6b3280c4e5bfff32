// The world of a build without MPI: this process alone.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mixsup/train/dist/world.hpp"

#include "launcher.hpp"

namespace mixsup::train::dist {

World::World() : exchange_(std::make_unique<LocalExchange>()) {
  if (const int n = detail::launched_size(); n > 1) {
    throw std::runtime_error(
        "started as one of " + std::to_string(n) +
        " processes (mpirun), but this mixsup was built without MPI (MIXSUP_MPI=OFF or no MPI "
        "found): each would train alone into the same run folder. Install libopenmpi-dev and "
        "reconfigure, or run a single process");
  }
}

World::~World() = default;

void World::abort(std::string_view who, std::string_view message) const {
  std::fprintf(stderr, "%.*s: error: %.*s\n", static_cast<int>(who.size()), who.data(),
               static_cast<int>(message.size()), message.data());
  std::exit(1);
}

bool World::built_with_mpi() noexcept {
  return false;
}

}  // namespace mixsup::train::dist
