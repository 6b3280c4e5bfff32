// mixsup export: a run folder's checkpoint -> frozen weights (batch norm folded). `mixsup
// train` exports at the end by itself; this exports any checkpoint, e.g. of a stopped run.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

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
};

void run_export(const ExportArgs& a) {
  const std::filesystem::path run = a.run;
  const detectors::Config config = read_model_config(run / "model_config.json");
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
  cmd->callback([a] { run_export(*a); });
}

}  // namespace mixsup::cli
