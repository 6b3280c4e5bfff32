// Forbidden: offline may not include runtime. Building this file must fail.
#include "mixsup_fixture/runtime_probe.hpp"

int offline_includes_runtime() {
  return mixsup_fixture::runtime_room;
}
