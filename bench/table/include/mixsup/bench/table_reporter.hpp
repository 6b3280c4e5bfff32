#pragma once

#include <string_view>

namespace mixsup::bench {

// Runs the registered benchmarks and prints a table of medians at the end. Unless the command
// line says otherwise, each benchmark runs 5 repetitions and only the aggregates are shown: the
// machine is shared and noisy, and a median of repetitions is what the notes quote.
int run_and_print_table(int argc, char** argv, std::string_view title);

}  // namespace mixsup::bench
