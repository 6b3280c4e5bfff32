// mixsup export: a run folder's checkpoint -> frozen weights (batch norm folded). `mixsup
// train` exports at the end by itself; this exports any checkpoint, e.g. of a stopped run.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/model/config_json.hpp"
#include "mixsup/train/graph_export.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "commands.hpp"
#include "model_config_file.hpp"

namespace mixsup::cli {
namespace {

struct ExportArgs {
  std::string run;
  std::string checkpoint;
  std::string out;
  std::vector<float> grid;  // x_min, x_max, y_min, y_max; empty: the run's
  std::int32_t max_pillars = 0;
};

// The weights on another BEV grid: the layers' shapes do not depend on it, but with x and y among
// the point features the network has only seen the coordinates of its training grid.
void regrid(const ExportArgs& a, detectors::Config& config) {
  if (!a.grid.empty()) {
    if (config.point_features.absolute_xy) {
      throw std::runtime_error(
          "export --grid: this model's pillar features hold the points' x and y, so it only "
          "knows its training grid; train it with --translation-invariant to run it on another");
    }
    config.grid.x_min = a.grid[0];
    config.grid.x_max = a.grid[1];
    config.grid.y_min = a.grid[2];
    config.grid.y_max = a.grid[3];
  }
  if (a.max_pillars > 0) {
    config.capacity.max_pillars = a.max_pillars;
  }
  if (const std::string_view problem = detectors::validate(config); !problem.empty()) {
    throw std::runtime_error("export: " + std::string(problem));
  }
}

void run_export(const ExportArgs& a) {
  const std::filesystem::path run = a.run;
  detectors::Config config = read_model_config(run / "model_config.json");
  if (config.refine.enabled) {
    // The checkpoint holds the first stage only; the second is trained after it and written
    // with it into RUN/weights.mixsupw at the end of the run.
    throw std::runtime_error("export: " + run.string() + " is a two-stage model (" +
                             std::string(detectors::model_name(config)) +
                             "); its weights are RUN/weights.mixsupw, written when training ends");
  }
  regrid(a, config);
  train::GraphTrainerConfig tc;
  tc.threads = 1;
  train::GraphTrainer trainer(detectors::build_graph(config), tc);
  const std::filesystem::path checkpoint =
      a.checkpoint.empty() ? run / "checkpoint.bin" : std::filesystem::path(a.checkpoint);
  (void)trainer.load_checkpoint(checkpoint);
  train::export_frozen(trainer, a.out, detectors::architecture_name(config.architecture),
                       model::config_to_json(config));
  std::printf("exported %s (step %lld) to %s\n", checkpoint.string().c_str(),
              static_cast<long long>(trainer.steps_done()), a.out.c_str());
}

}  // namespace

void add_export(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export", "Frozen weights (batch norm folded) from a training run's checkpoint");
  auto a = std::make_shared<ExportArgs>();
  cmd->add_option("--run", a->run, "Run folder of mixsup train (holds model_config.json)")
      ->required();
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint file (default RUN/checkpoint.bin)");
  cmd->add_option("--out", a->out, "Weights file to write")->required();
  cmd->add_option("--grid", a->grid,
                  "Run the weights on this BEV region instead of the training grid: "
                  "X_MIN,X_MAX,Y_MIN,Y_MAX in metres (e.g. -51.2,51.2,-51.2,51.2 for the full "
                  "circle; whole pillars, a multiple of 8 of them per side). Only for models "
                  "trained with --translation-invariant")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--max-pillars", a->max_pillars,
                  "Non-empty pillars the weights' capacity allows (a larger grid holds more)")
      ->check(CLI::PositiveNumber);
  cmd->callback([a] { run_export(*a); });
}

}  // namespace mixsup::cli
