// The qsphere subcommands: each registers its options on the CLI11 app and runs when chosen.
// Units as the library's (particle length unit, depths /R). Thread-safety: single-threaded CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "tools/cli_support.hpp"

namespace qsphere::cli {

/// A subcommand's action, run after parsing; returns the process exit code.
using Action = std::function<int()>;

void add_generate(CLI::App& app, const GlobalOptions& g, Action& action);
void add_rho(CLI::App& app, const GlobalOptions& g, Action& action);
void add_profile(CLI::App& app, const GlobalOptions& g, Action& action);
void add_props(CLI::App& app, const GlobalOptions& g, Action& action);
void add_mesh(CLI::App& app, const GlobalOptions& g, Action& action);
void add_export(CLI::App& app, const GlobalOptions& g, Action& action);
void add_bench(CLI::App& app, const GlobalOptions& g, Action& action);
void add_optimize(CLI::App& app, const GlobalOptions& g, Action& action);
void add_table1(CLI::App& app, const GlobalOptions& g, Action& action);
void add_impact(CLI::App& app, const GlobalOptions& g, Action& action);

}  // namespace qsphere::cli
