// `qsphere props`, `mesh` and `export`: mass properties, meshes and clump files of any clump.
// Registers the subcommand on the app; its action runs when chosen. Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cli_options.hpp"

namespace qsphere::cli {

void add_props(CLI::App& app, const GlobalOptions& g, Action& action);
void add_mesh(CLI::App& app, const GlobalOptions& g, Action& action);
void add_export(CLI::App& app, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
