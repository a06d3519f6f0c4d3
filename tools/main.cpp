// The qsphere command: parses the command line, runs one subcommand, and maps the library's one
// error model (geometry/base/error.hpp) to exit codes, here and nowhere else: 0 ok, 2 bad input or
// usage, 130 interrupted, a failed step's own code, 1 any other failure. Under mpirun/srun it
// also decides what each rank does (impact: its block of impacts; reproduce and pareto: rank 0
// runs the plan, the others serve its steps; anything else: rank 0 alone) and stops every rank
// when one fails. Thread-safety: single-threaded driver.
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/base/nearest_name.hpp"
#include "geometry/base/version.hpp"
#include "tools/commands.hpp"
#include "tools/study/data_dir.hpp"
#include "tools/study/mpi_ranks.hpp"
#include "tools/study/study_plan.hpp"

namespace {

// An error message on stderr. With several ranks, a rank other than 0 waits a second first and
// names itself: an error that every rank meets (bad input) is then printed once, by rank 0,
// whose MPI_Abort stops the others before they print; one that only this rank meets (a file
// its node cannot see) still reaches the user.
void report(const char* format, ...) {
  using namespace qsphere::cli;
  if (rank_count() > 1 && this_rank() > 0) {
    sleep(1);
    std::fprintf(stderr, "qsphere (rank %d of %d): ", this_rank(), rank_count());
  } else {
    std::fprintf(stderr, "qsphere: ");
  }
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fflush(stderr);
}

int run(int argc, char** argv);

// Ctrl-C or SIGTERM in a command that does not stop cleanly by itself (those that do install
// StopOnSignal over this): say so, and exit as the shell expects (128 + the signal). Every output
// is written to a temporary file renamed when complete, so none is left half-written.
extern "C" void on_interrupt(int sig) {
  static const char message[] = "qsphere: interrupted; nothing more was written\n";
  [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, message, sizeof message - 1);
  ::_exit(128 + sig);
}

// The subcommand chain named on the command line ("bench dem"), its deepest App, and the first
// word that names none where a subcommand was expected (empty: none such). Options' values are
// skipped for the global --threads only; a value elsewhere comes after its subcommand's name.
struct CommandWords {
  CLI::App* app = nullptr;
  std::string path, stray;
};
CommandWords command_words(CLI::App& app, int argc, char** argv) {
  CommandWords w{&app, "", ""};
  for (int i = 1; i < argc; ++i) {
    const std::string t = argv[i];
    if (t == "--threads") {
      ++i;
      continue;
    }
    if (t.empty() || t[0] == '-') continue;
    const auto subs = w.app->get_subcommands([&](const CLI::App* c) { return c->get_name() == t; });
    if (subs.empty()) {
      if (w.app == &app || !w.app->get_subcommands({}).empty()) w.stray = t;  // a subcommand was expected
      break;
    }
    w.app = subs.front();
    w.path += (w.path.empty() ? "" : " ") + t;
  }
  return w;
}

// "unknown subcommand 'optimise' (did you mean 'optimize'?)" for a word under `parent`.
std::string unknown_subcommand(CLI::App& parent, bool top, const std::string& word) {
  std::vector<std::string> names;
  if (top) names.push_back("help");
  for (const CLI::App* c : parent.get_subcommands({})) names.push_back(c->get_name());
  const std::string near = qsphere::nearest_name(word, names);
  return "unknown subcommand '" + word + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)");
}

// A parse error in the user's words: the nearest subcommand or option to a misspelt one, and the
// help of the subcommand that was meant.
std::string explain(CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
  const CommandWords w = command_words(app, argc, argv);
  const std::string run_help = "Run 'qsphere " + (w.path.empty() ? "" : w.path + " ") + "--help' for ";
  const std::string help = run_help + (w.path.empty() ? "the subcommands" : "its options") + ".";
  if (!w.stray.empty())
    return unknown_subcommand(*w.app, w.app == &app, w.stray) + "\n" + run_help + (w.path.empty() ? "" : "its ") + "subcommands.";
  // Options that neither the subcommand nor the program knows, with the nearest known one.
  std::string unknown;
  for (int i = 1; i < argc; ++i) {
    std::string t = argv[i];
    if (t.size() < 2 || t[0] != '-' || (t[1] >= '0' && t[1] <= '9') || t[1] == '.') continue;
    if (const auto eq = t.find('='); eq != std::string::npos) t.resize(eq);
    if (t == "--help" || t == "-h" || w.app->get_option_no_throw(t) || app.get_option_no_throw(t)) continue;
    std::vector<std::string> names;
    for (const CLI::App* a : {static_cast<const CLI::App*>(w.app), static_cast<const CLI::App*>(&app)})
      for (const CLI::Option* o : a->get_options()) {
        for (const auto& l : o->get_lnames()) names.push_back("--" + l);
        for (const auto& s : o->get_snames()) names.push_back("-" + s);
      }
    const std::string near = qsphere::nearest_name(t, names);
    unknown += (unknown.empty() ? "" : "\n") + std::string("unknown option ") + t +
               (w.path.empty() ? "" : " for '" + w.path + "'") + (near.empty() ? "" : " (did you mean " + near + "?)");
  }
  if (!unknown.empty()) return unknown + "\n" + help;
  return std::string(e.what()) + "\n" + help;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace qsphere;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  // A step of a study plan goes when its runner goes (SIGKILL included), before any work.
  if (!cli::follow_plan_parent()) {
    std::fprintf(stderr, "qsphere: the study that started this step (%s) has ended; nothing done\n", cli::kPlanParentVariable);
    return 130;
  }
  try {
    cli::init_ranks(&argc, &argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "qsphere: error: %s\n", e.what());
    return cli::finish_ranks(2);
  }
  return cli::finish_ranks(run(argc, argv));
}

namespace {

int run(int argc, char** argv) {
  using namespace qsphere;
  CLI::App app{
      "qsphere: randomly shaped quasi-spherical multi-sphere particles (Kacianauskas, Tumonis &\n"
      "Dziugys, Granular Matter 2014). Geometry is normalised by the enveloping radius R; impacts\n"
      "(impact, bench dem) are in SI units."};
  app.set_version_flag("--version", std::string(kVersion));
  app.footer("Data (scenes, particles, the paper's tables): " + cli::data_dir().string() +
             "\nDocs: docs/ in the source tree; 'qsphere help SUBCOMMAND' for a subcommand's options.");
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
  cli::add_fit(app, g, action);
  cli::add_table1(app, g, action);
  cli::add_impact(app, g, action);
  cli::add_support(app, g, action);
  cli::add_render(app, g, action);
  cli::add_reproduce(app, g, action);
  cli::add_pareto(app, g, action);
  cli::add_compare(app, g, action);
  // `qsphere help [SUBCOMMAND...]` is `qsphere [SUBCOMMAND...] --help`.
  if (argc >= 2 && std::string(argv[1]) == "help") {
    CLI::App* target = &app;
    std::string prefix;  // the usage line's words before the subcommand's own name
    for (int i = 2; i < argc; ++i) {
      const auto subs = target->get_subcommands([&](const CLI::App* c) { return c->get_name() == argv[i]; });
      if (subs.empty()) {
        report("%s\nRun 'qsphere --help' for the subcommands.\n", unknown_subcommand(*target, false, argv[i]).c_str());
        return 2;
      }
      prefix += (prefix.empty() ? "qsphere" : " " + target->get_name());
      target = subs.front();
    }
    std::fputs(target->help(prefix).c_str(), stdout);
    return 0;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    report("%s\n", explain(app, argc, argv, e).c_str());
    return 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (g.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(g.threads));
  // What each rank does: impact splits its impacts; reproduce and pareto run their plan on rank
  // 0 and serve its steps elsewhere; other commands run on rank 0 alone (they are quick, or one
  // optimisation, which is not divided).
  const std::string command = app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name();
  const bool plan_command = command == "reproduce" || command == "pareto";
  const int ranks = cli::rank_count(), rank = cli::this_rank();
  if (rank > 0) g.quiet = true;  // one progress bar: rank 0's
  try {
    if (ranks > 1 && rank > 0 && plan_command) return cli::serve_plan_steps(g.threads);
    if (ranks > 1 && rank > 0 && command != "impact") return 0;
    if (ranks > 1 && !plan_command && command != "impact")
      std::fprintf(stderr, "qsphere: %s runs on rank 0 alone; ranks 1 to %d have nothing to do\n", command.c_str(), ranks - 1);
    const int code = action ? action() : 2;
    if (ranks > 1 && plan_command) cli::release_plan_servers();
    return code;
  } catch (const InputError& e) {
    report("error: %s\n", option_message(e, "--", '-').c_str());
    return 2;
  } catch (const Interrupted& e) {
    report("%s\n", e.what());
    return 130;
  } catch (const StepError& e) {
    report("error: %s\n", e.what());
    return e.exit_code();
  } catch (const Error& e) {
    report("error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    report("internal error: %s\n", e.what());
    return 1;
  }
}

}  // namespace
