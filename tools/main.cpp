// The qsphere command: parses the command line, runs one subcommand, and maps the library's one
// error model (geometry/error.hpp) to exit codes, here and nowhere else: 0 ok, 2 bad input or
// usage, 130 interrupted, a failed step's own code, 1 any other failure. Thread-safety:
// single-threaded driver.
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <memory>

#include "geometry/error.hpp"
#include "geometry/version.hpp"
#include "tools/commands.hpp"
#include "tools/study_plan.hpp"

int main(int argc, char** argv) {
  using namespace qsphere;
  // A step of a study plan goes when its runner goes (SIGKILL included), before any work.
  if (!cli::follow_plan_parent()) {
    std::fprintf(stderr, "qsphere: the study that started this step (%s) has ended; nothing done\n", cli::kPlanParentVariable);
    return 130;
  }
  CLI::App app{
      "qsphere: randomly shaped quasi-spherical multi-sphere particles (Kacianauskas, Tumonis &\n"
      "Dziugys, Granular Matter 2014). Geometry is normalised by the enveloping radius R; impacts\n"
      "(impact, bench dem) are in SI units."};
  app.set_version_flag("--version", std::string(kVersion));
  app.require_subcommand(1);
  // Global options are accepted after the subcommand too (`qsphere impact s.toml --threads 1`):
  // what a subcommand does not know falls through to here. Set before the subcommands, which
  // inherit it.
  app.fallthrough();
  cli::GlobalOptions g;
  app.add_option("--threads", g.threads, "worker threads (0 = all cores)")
      ->check(cli::in_range(0, 4096));
  app.add_flag("--quiet", g.quiet, "no progress bars on stderr");
  cli::Action action;
  cli::add_generate(app, g, action);
  cli::add_rho(app, g, action);
  cli::add_profile(app, g, action);
  cli::add_props(app, g, action);
  cli::add_mesh(app, g, action);
  cli::add_export(app, g, action);
  cli::add_bench(app, g, action);
  cli::add_optimize(app, g, action);
  cli::add_table1(app, g, action);
  cli::add_impact(app, g, action);
  cli::add_support(app, g, action);
  cli::add_render(app, g, action);
  cli::add_reproduce(app, g, action);
  cli::add_pareto(app, g, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "qsphere: %s\nRun 'qsphere --help' for usage.\n", e.what());
    return 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (g.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(g.threads));
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "qsphere: error: %s\n", e.what());
    return 2;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "qsphere: %s\n", e.what());
    return 130;
  } catch (const StepError& e) {
    std::fprintf(stderr, "qsphere: error: %s\n", e.what());
    return e.exit_code();
  } catch (const Error& e) {
    std::fprintf(stderr, "qsphere: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qsphere: internal error: %s\n", e.what());
    return 1;
  }
}
