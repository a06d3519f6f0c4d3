// `qsphere table1`: the paper's Table 1 from particle files.
// Registers the subcommand on the app; its action runs when chosen. Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_table1(CLI::App& app, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
