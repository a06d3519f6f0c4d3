// `qsphere optimize`: statistically similar irregular particles (the paper's section 3; the
// search is optimize/shape_optimizer). Normalised units (R = 1). Thread-safety: single-threaded CLI; SIGINT/SIGTERM only set
// an atomic flag (StopOnSignal).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/model/clump_io.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/base/version.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "tools/study/particle_optimize.hpp"
#include "optimize/shape_checkpoint.hpp"
#include "optimize/shape_optimizer.hpp"
#include "tools/study/data_dir.hpp"
#include "tools/cmd_optimize.hpp"
#include "tools/cli_options.hpp"

namespace qsphere::cli {

namespace {

struct OptimizeArgs {
  std::string reference, output, checkpoint;
  optimize::ParticleOptimizeOptions o;
};

}  // namespace

void add_optimize(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("optimize", "irregular particle whose depth histogram matches a reference");
  cmd->footer(
      "Heuristic random optimisation (Li & Rhinehart 1998) with threshold accepting (Dueck &\n"
      "Scheuer 1990) of N subspheres on the rays through a Fibonacci grid: radius R_k and sink\n"
      "s_k = R - |X_k| - R_k per subsphere (and a tangential offset with --free-directions), goal\n"
      "g = sum_j |p_ref,j - p_j| on the reference's --bins equal bins over [0, z_max,ref] (solid-\n"
      "angle measure; p_ref exact, p from training directions: a randomly rotated Fibonacci set\n"
      "redrawn every --refresh evaluations, so the search cannot overfit one set, growing from\n"
      "--rays-start to --rays over the budget). A trial up to T worse is accepted, T falling from\n"
      "--threshold to 0 over the budget. Defaults: R_k in [0.5, 1.5] r_c, r_c = r_ref sqrt(N_ref/N);\n"
      "s_k in [0, 2 depth_ref]. Constraints: inside and touching the envelope and no dent deeper\n"
      "than r_min (each trial); no hole, cliff or overhang (exact, for each trial that could be\n"
      "accepted); the final particle's radial graph is checked. The histogram error is reported on\n"
      "the training rays and, held out, exactly (100 g %). Ctrl-C/SIGTERM with --checkpoint saves\n"
      "the state; the same command resumes it.\n"
      "--match contact|both aims at what the wall sees instead (or as well): g_contact = W1(F_max)/\n"
      "mean F_max,ref + W1(T_c)/mean T_c,ref + KS(F_max) + |P_multi - P_multi,ref| of the single-\n"
      "contact predictions (qsphere support) on --contact-directions directions of the --scene's\n"
      "orientation measure (W1: the L1 distance of the CDFs; KS: their largest difference); both\n"
      "minimises g_depth + W g_contact (W: --contact-weight). The scene's mass model must not\n"
      "depend on the shape (not solid). meta.contact holds the terms, held out exactly.");
  auto a = std::make_shared<OptimizeArgs>();
  cmd->add_option("--reference", a->reference, "reference particle file")->required();
  cmd->add_option("--n", a->o.n, "number of subspheres")->capture_default_str()->check(in_range(4, 100000));
  cmd->add_option("--seed", a->o.seed, "random seed (written into the output)")->capture_default_str();
  cmd->add_option("--bins", a->o.bins, "histogram bins")->capture_default_str()->check(in_range(2, 1000));
  cmd->add_option("--rays", a->o.rays, "training directions at the end of the budget (0: 400000)")
      ->capture_default_str()
      ->check(in_range(std::uint64_t(0), std::uint64_t(100000000)));
  cmd->add_option("--rays-start", a->o.rays_start, "training directions at the start (0: 50000, at most --rays)")
      ->capture_default_str()
      ->check(in_range(std::uint64_t(0), std::uint64_t(100000000)));
  cmd->add_option("--threshold", a->o.threshold, "initial acceptance threshold in goal units (0: greedy)")
      ->capture_default_str()
      ->check(in_range(0.0, 1.0));
  cmd->add_option("--max-evals", a->o.max_evals, "evaluation budget (0: none)")->capture_default_str();
  cmd->add_option("--max-seconds", a->o.max_seconds, "time budget (0: none)")->capture_default_str();
  cmd->add_option("--target", a->o.target, "stop when the training goal g is at most this")->capture_default_str();
  cmd->add_option("--stall", a->o.stall, "stop after this many evaluations without improvement (0: off)")->capture_default_str();
  cmd->add_option("--refresh", a->o.refresh, "redraw the training rays every this many evaluations (0: never)")->capture_default_str();
  cmd->add_option("--r-min", a->o.r_min, "lower radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--r-max", a->o.r_max, "upper radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--sink-max", a->o.sink_max, "upper bound of s_k /R (0: default)")->capture_default_str();
  cmd->add_flag("--free-directions", a->o.free_directions, "allow a tangential displacement of each centre");
  cmd->add_option("--starts", a->o.starts,
                  "independent chains under a time budget, sharing the threads; the exactly closest result is kept")
      ->capture_default_str()->check(in_range(1, 64));
  cmd->add_option("--match", a->o.match, "goal: depth (the paper's histogram) | contact (the wall's view) | both")
      ->capture_default_str()->check(CLI::IsMember({"depth", "contact", "both"}));
  cmd->add_option("--scene", a->o.scene, "impact scene (TOML) of the contact goal: materials, v0, mass, rotation, orientations");
  cmd->add_option("--contact-weight", a->o.contact_weight, "W of g_depth + W g_contact (--match both)")->capture_default_str();
  cmd->add_option("--contact-directions", a->o.contact_directions, "training directions of the contact goal")
      ->capture_default_str()->check(in_range(std::uint64_t(1000), std::uint64_t(2000000)));
  cmd->add_option("--checkpoint", a->checkpoint, "state file for interrupt and resume");
  cmd->add_option("-o,--output", a->output, "output particle file")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      // SIGINT/SIGTERM from the first instruction on only set the stop flag: one during the
      // set-up stops the search before its first evaluation, so the command always ends with a
      // clean code (130 and a checkpoint if asked for), never by the signal.
      const StopOnSignal stop;
      optimize::check_options(a->o);  // before any file is read, as always
      const EmbreeDevice device;
      const ParticleFile rf = read_any_clump(a->reference).file;
      std::optional<optimize::CheckpointFile> saved;
      if (!a->checkpoint.empty() && std::filesystem::exists(a->checkpoint))
        saved = optimize::parse_checkpoint(read_text(a->checkpoint), a->checkpoint);
      Progress bar("optimize N=" + std::to_string(a->o.n), g);
      a->o.progress = [&bar](double f) { bar.update(std::uint64_t(1000 * f), 1000); };
      a->o.best = [&bar](std::uint64_t evals, double goal) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%llu evaluations, best error %.3f %%", (unsigned long long)evals, 100 * goal);
        bar.figure(buf);
      };
      a->o.stop = &stop.flag();
      const optimize::ParticleOptimizeResult r =
          optimize::optimize_particle(rf, a->reference, a->o, device, saved ? &*saved : nullptr, a->checkpoint);
      if (r.interrupted) {
        const auto evals = (unsigned long long)r.checkpoint.checkpoint.state.evals;
        // A stop before the first evaluation has no particle to give.
        if (evals > 0) {
          write_file_atomic(a->output, particle_to_json(r.particle));
          std::fprintf(stderr, "qsphere: interrupted after %llu evaluations; the best particle so far (training error %.3g %%, not checked "
                       "on held-out rays) written to %s, marked \"interrupted\"\n",
                       evals, 100 * r.checkpoint.checkpoint.state.goal, a->output.c_str());
        } else {
          std::fprintf(stderr, "qsphere: interrupted before the first evaluation; no particle written\n");
        }
        if (a->checkpoint.empty()) {
          std::fprintf(stderr, "qsphere: no checkpoint (use --checkpoint to resume)\n");
        } else {
          write_file_atomic(a->checkpoint, optimize::checkpoint_json(r.checkpoint));
          std::fprintf(stderr, "qsphere: state saved to %s\n", a->checkpoint.c_str());
        }
        return 130;
      }
      bar.update(1000, 1000);  // the search and its held-out check are done, whichever rule stopped it
      write_file_atomic(a->output, particle_to_json(r.particle));
      if (!a->checkpoint.empty()) std::filesystem::remove(a->checkpoint);
      write_stdout(optimize::optimize_report(r, a->output));
      return 0;
    };
  });
}

}  // namespace qsphere::cli
