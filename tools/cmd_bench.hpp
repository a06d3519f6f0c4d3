// `qsphere bench` and `bench accuracy`: what accuracy costs in time.
// Registers the subcommand on the app; its action runs when chosen. Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_bench(CLI::App& app, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
