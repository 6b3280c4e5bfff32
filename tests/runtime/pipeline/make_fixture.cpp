// Writes what the mixsup-runtime program tests need: DIR/model.mxw (the tiny config, seeded
// random weights) and DIR/data, a KITTI-layout data set of three synthetic frames. With
// --default: the default config and three default 64-beam sim frames (for trying the program
// at full size: --print-plan, --bench-frames).

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "mixsup/io/frame.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

#include "pipeline_fixture.hpp"

int main(int argc, char** argv) {
  const bool full = argc == 3 && std::string(argv[2]) == "--default";
  if (argc != 2 && !full) {
    std::fprintf(stderr, "usage: %s DIR [--default]\n", argv[0]);
    return 2;
  }
  try {
    namespace rtt = mixsup::runtime::testing;
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir / "data");
    const std::filesystem::path tmp = rtt::write_random_weights(
        full ? mixsup::detectors::Config{} : rtt::tiny_config(), "fixture", 3);
    std::filesystem::copy_file(tmp, dir / "model.mxw",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::remove(tmp);
    for (int f = 0; f < 3; ++f) {
      char id[16];
      std::snprintf(id, sizeof id, "%06d", f);
      mixsup::io::Frame frame;
      if (full) {
        frame = mixsup::sim::simulate_frame(mixsup::sim::preset("default"), {},
                                            static_cast<std::uint64_t>(f + 1), id);
      } else {
        frame.id = id;
        frame.points = rtt::synthetic_frame(static_cast<std::uint64_t>(f), 1200);
      }
      mixsup::kitti::write_frame(dir / "data", frame);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_fixture: %s\n", e.what());
    return 1;
  }
}
