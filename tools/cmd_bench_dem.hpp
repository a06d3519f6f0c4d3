// `qsphere bench dem`: impact accuracy against time per step size.
// Registers the subcommand on the app; its action runs when chosen. Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_bench_dem(CLI::App& bench, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
