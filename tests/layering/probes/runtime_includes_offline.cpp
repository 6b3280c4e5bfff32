// Forbidden: runtime may not include offline. Building this file must fail.
#include "mixsup_fixture/offline_probe.hpp"

int runtime_includes_offline() {
  return mixsup_fixture::offline_room;
}
