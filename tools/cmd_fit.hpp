// `qsphere fit`: multi-sphere particles fitted to a real shape (a closed triangle mesh).
// Registers the subcommand on the app; its action runs when chosen. Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_fit(CLI::App& app, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
