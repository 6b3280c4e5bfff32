// mixsup: the offline command-line tool. Errors become one clear line and exit status 1;
// usage errors exit with CLI11's code (and a hint to use --help).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "mixsup: label-efficient LiDAR 3D detection (MixSup). Synthetic data, mixed-grained "
      "labels, statistics and pictures of KITTI-layout data sets; training, detection, evaluation "
      "and export of the centerpoint-pillar detector; replay and listen on DDS."};
  app.require_subcommand(1);
  mixsup::cli::add_sim(app);
  mixsup::cli::add_labels(app);
  mixsup::cli::add_stats(app);
  mixsup::cli::add_render(app);
  mixsup::cli::add_train(app);
  mixsup::cli::add_detect(app);
  mixsup::cli::add_eval(app);
  mixsup::cli::add_operating_points(app);
  mixsup::cli::add_export(app);
  mixsup::cli::add_compare(app);
  mixsup::cli::add_pseudo(app);
  mixsup::cli::add_autolabel(app);
  mixsup::cli::add_pq(app);
#ifdef MIXSUP_WITH_ANNOTATE
  mixsup::cli::add_annotate(app);
#endif
#ifdef MIXSUP_WITH_DDS
  mixsup::cli::add_replay(app);
  mixsup::cli::add_listen(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    const CLI::App* sub = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    std::fprintf(stderr, "mixsup%s%s: error: %s\n", sub != nullptr ? " " : "",
                 sub != nullptr ? sub->get_name().c_str() : "", e.what());
    return 1;
  }
  return 0;
}
