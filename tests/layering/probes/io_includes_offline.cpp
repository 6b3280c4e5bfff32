// Forbidden: io may not include offline. Building this file must fail.
#include "mixsup_fixture/offline_probe.hpp"

int io_includes_offline() {
  return mixsup_fixture::offline_room;
}
