#pragma once
// Each subcommand of the `mixsup` tool registers its options and its action on the app.

namespace CLI {
class App;
}

namespace mixsup::cli {

void add_sim(CLI::App& app);
void add_labels(CLI::App& app);
void add_stats(CLI::App& app);
void add_render(CLI::App& app);
void add_train(CLI::App& app);
void add_detect(CLI::App& app);
void add_eval(CLI::App& app);
void add_operating_points(CLI::App& app);
void add_export(CLI::App& app);
void add_compare(CLI::App& app);
void add_pseudo(CLI::App& app);
void add_autolabel(CLI::App& app);
void add_pq(CLI::App& app);
#ifdef MIXSUP_WITH_ANNOTATE
void add_annotate(CLI::App& app);
#endif
#ifdef MIXSUP_WITH_DDS
void add_replay(CLI::App& app);
void add_listen(CLI::App& app);
#endif

}  // namespace mixsup::cli
