// Forbidden: models may not include io. Building this file must fail.
#include "mixsup_fixture/io_probe.hpp"

int models_includes_io() {
  return mixsup_fixture::io_room;
}
