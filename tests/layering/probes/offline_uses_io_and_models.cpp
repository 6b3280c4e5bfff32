// Allowed: offline may include io and models. This file must build.
#include "mixsup_fixture/io_probe.hpp"
#include "mixsup_fixture/models_probe.hpp"

int offline_uses_io_and_models() {
  return mixsup_fixture::io_room + mixsup_fixture::models_room;
}
