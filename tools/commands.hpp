// The qsphere subcommands: each registers its options on the CLI11 app and runs when chosen.
// Units as the library's (particle length unit, depths /R). Thread-safety: single-threaded CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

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
void add_support(CLI::App& app, const GlobalOptions& g, Action& action);
void add_render(CLI::App& app, const GlobalOptions& g, Action& action);
void add_reproduce(CLI::App& app, const GlobalOptions& g, Action& action);
void add_pareto(CLI::App& app, const GlobalOptions& g, Action& action);

/// A rerun of the reference's impacts with one of the scene's modelling choices changed.
struct StudyVariant {
  enum Kind { orientation, mass, rotation } kind;
  std::string dir;                ///< OUT/impacts/<dir>
  std::string label;              ///< the report's name for it, e.g. "orientations uniform (Haar)"
  std::vector<std::string> args;  ///< the `impact` options that make it, e.g. {"--mass", "solid"}
  bool paired;                    ///< same orientations as the scene's run: compared impact by impact
};

/// report.md of a reproduction in `out` (see tools/study_report.cpp); `variants` as run; with
/// `realisations` > 1 the section on them (tools/study_realisations.hpp); with
/// `equivalent_weight` > 0 the section on the impact-equivalent particles a*–d* closes it.
std::string study_report(const std::filesystem::path& out, const std::string& scene, std::uint64_t seed,
                         std::uint64_t impacts, const std::string& optimize_budget, bool plots,
                         const std::vector<StudyVariant>& variants, std::size_t realisations = 1,
                         double equivalent_weight = 0);

}  // namespace qsphere::cli
