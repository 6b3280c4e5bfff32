#include "mixsup/bench/table_reporter.hpp"

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

namespace mixsup::bench {
namespace {

struct Row {
  std::string name;
  double time;
  const char* unit;
  double items_per_second;
  double cv;             // coefficient of variation of the repetitions, when known
  std::string counters;  // the benchmark's own counters (medians), "name value, ..."
};

class TableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Aggregate) {
        continue;
      }
      if (run.aggregate_name == "median") {
        const auto it = run.counters.find("items_per_second");
        std::string counters;
        for (const auto& [name, counter] : run.counters) {
          if (name == "items_per_second") {
            continue;
          }
          char value[64];
          std::snprintf(value, sizeof value, "%s%s %.4g", counters.empty() ? "" : ", ",
                        name.c_str(), counter.value);
          counters += value;
        }
        rows_.push_back({run.run_name.str(), run.GetAdjustedRealTime(),
                         benchmark::GetTimeUnitString(run.time_unit),
                         it == run.counters.end() ? 0.0 : it->second.value, -1.0,
                         std::move(counters)});
      } else if (run.aggregate_name == "cv" && !rows_.empty() &&
                 rows_.back().name == run.run_name.str()) {
        rows_.back().cv = run.real_accumulated_time;  // a ratio, not a time
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Print(std::string_view title) const {
    std::printf("\n## %.*s (medians)\n\n", static_cast<int>(title.size()), title.data());
    std::printf("| benchmark | time | items/s | cv | counters |\n|---|---:|---:|---:|---|\n");
    for (const Row& r : rows_) {
      char items[32] = "";
      if (r.items_per_second > 0.0) {
        std::snprintf(items, sizeof items, "%.3g", r.items_per_second);
      }
      char cv[32] = "";
      if (r.cv >= 0.0) {
        std::snprintf(cv, sizeof cv, "%.1f %%", 100.0 * r.cv);
      }
      std::printf("| %s | %.4g %s | %s | %s | %s |\n", r.name.c_str(), r.time, r.unit, items, cv,
                  r.counters.c_str());
    }
  }

 private:
  std::vector<Row> rows_;
};

bool has_flag(int argc, char** argv, std::string_view flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]).starts_with(flag)) {
      return true;
    }
  }
  return false;
}

}  // namespace

int run_and_print_table(int argc, char** argv, std::string_view title) {
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=5";
  std::string aggregates = "--benchmark_report_aggregates_only=true";
  if (!has_flag(argc, argv, "--benchmark_repetitions")) {
    args.push_back(reps.data());
  }
  if (!has_flag(argc, argv, "--benchmark_report_aggregates_only")) {
    args.push_back(aggregates.data());
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) {
    return 1;
  }
  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.Print(title);
  benchmark::Shutdown();
  return 0;
}

}  // namespace mixsup::bench
