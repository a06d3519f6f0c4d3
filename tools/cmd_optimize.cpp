// `qsphere optimize` (statistically similar irregular particles, the paper's section 3) and
// `qsphere table1` (the paper's Table 1 recomputed from files). Normalised units (R = 1).
// Thread-safety: single-threaded CLI; SIGINT/SIGTERM only set an atomic flag.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include "geometry/error.hpp"
#include "geometry/exact_statistics.hpp"
#include "geometry/particle_io.hpp"
#include "geometry/version.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_problem.hpp"
#include "tools/commands.hpp"

namespace qsphere::cli {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

// The reference's exact histogram on B bins over [0, z_max], and its generation parameters.
optimize::ReferenceHistogram reference_histogram(const Particle& ref, const std::string& path, int bins) {
  ExactOptions eo;
  eo.bins = bins;
  const ExactProfile e = exact_profile(ref, eo);
  if (!e.graph.radial_graph) throw InputError(path, "outer surface", e.graph.summary());
  optimize::ReferenceHistogram h;
  h.edges = e.edges;
  h.p = e.solid_angle.p;
  h.n = ref.spheres.size();
  double rsum = 0, depth = 0;
  for (const auto& s : ref.spheres) {
    rsum += s.radius;
    depth = std::max(depth, 1.0 - (s.centre.norm() + s.radius) / ref.enveloping_radius);
  }
  h.radius = rsum / double(h.n) / ref.enveloping_radius;
  h.depth = std::max(depth, 1e-3);
  return h;
}

struct OptimizeArgs {
  std::string reference, output, checkpoint;
  std::size_t n = 160;
  std::uint64_t seed = 1, rays = 0, max_evals = 0, stall = 0, refresh = 4000, starts = 4;
  int bins = 20;
  double max_seconds = 55, target = 0, r_min = 0, r_max = 0, sink_max = 0;
  bool free_directions = false;
};

nlohmann::json state_json(const optimize::HroState& s) {
  return {{"x", s.x}, {"sigma", s.sigma}, {"goal", s.goal}, {"evals", s.evals}, {"accepted", s.accepted},
          {"last_improvement", s.last_improvement}, {"seconds", s.seconds}, {"rng_state", s.rng_state}};
}

optimize::HroState state_from(const nlohmann::json& j) {
  optimize::HroState s;
  s.x = j.at("x").get<std::vector<double>>();
  s.sigma = j.at("sigma").get<std::vector<double>>();
  s.goal = j.at("goal");
  s.evals = j.at("evals");
  s.accepted = j.at("accepted");
  s.last_improvement = j.at("last_improvement");
  s.seconds = j.at("seconds");
  s.rng_state = j.at("rng_state");
  return s;
}

}  // namespace

void add_optimize(CLI::App& app, const GlobalOptions& g, Action& action) {
  auto* cmd = app.add_subcommand("optimize", "irregular particle whose depth histogram matches a reference");
  cmd->footer(
      "Heuristic random optimisation (Li & Rhinehart 1998) of N subspheres on the rays through a\n"
      "Fibonacci grid: radius R_k and sink s_k = R - |X_k| - R_k per subsphere (and a tangential\n"
      "offset with --free-directions), goal g = sum_j |p_ref,j - p_j| on the reference's --bins\n"
      "equal bins over [0, z_max,ref] (solid-angle measure; p_ref exact, p from --rays directions,\n"
      "a randomly rotated Fibonacci set redrawn every --refresh evaluations so the search cannot\n"
      "overfit one set). Defaults: R_k in [0.5, 1.5] r_c, r_c = r_ref sqrt(N_ref/N); s_k in\n"
      "[0, 2 depth_ref]. Constraints: inside and touching the envelope and no dent deeper than r_min\n"
      "(each trial); no hole, cliff or overhang (exact, for each trial at least as good as the\n"
      "current point: worse ones are rejected anyway); the final particle's radial graph is checked.\n"
      "The histogram error is reported on the training rays and, held out, exactly (100 g %).\n"
      "Ctrl-C/SIGTERM with --checkpoint saves the state; the same command resumes it.");
  auto a = std::make_shared<OptimizeArgs>();
  cmd->add_option("--reference", a->reference, "reference particle file")->required();
  cmd->add_option("--n", a->n, "number of subspheres")->capture_default_str()->check(CLI::Range(4, 100000));
  cmd->add_option("--seed", a->seed, "random seed (written into the output)")->capture_default_str();
  cmd->add_option("--bins", a->bins, "histogram bins")->capture_default_str()->check(CLI::Range(2, 1000));
  cmd->add_option("--rays", a->rays, "training directions (0: 10000 N within [200000, 800000])")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t(0), std::uint64_t(100000000)));
  cmd->add_option("--max-evals", a->max_evals, "evaluation budget (0: none)")->capture_default_str();
  cmd->add_option("--max-seconds", a->max_seconds, "time budget (0: none)")->capture_default_str();
  cmd->add_option("--target", a->target, "stop when the training goal g is at most this")->capture_default_str();
  cmd->add_option("--stall", a->stall, "stop after this many evaluations without improvement (0: off)")->capture_default_str();
  cmd->add_option("--refresh", a->refresh, "redraw the training rays every this many evaluations (0: never)")->capture_default_str();
  cmd->add_option("--r-min", a->r_min, "lower radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--r-max", a->r_max, "upper radius bound /R (0: default)")->capture_default_str();
  cmd->add_option("--sink-max", a->sink_max, "upper bound of s_k /R (0: default)")->capture_default_str();
  cmd->add_flag("--free-directions", a->free_directions, "allow a tangential displacement of each centre");
  cmd->add_option("--starts", a->starts,
                  "independent starts run concurrently for the first 40 % of a time budget; the best two continue, one per thread, and the better is kept")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--checkpoint", a->checkpoint, "state file for interrupt and resume");
  cmd->add_option("-o,--output", a->output, "output particle file")->required();
  cmd->callback([a, &g, &action] {
    action = [a, &g] {
      if (a->max_evals == 0 && a->max_seconds <= 0 && a->stall == 0 && a->target <= 0)
        throw InputError("--max-evals", "", "give at least one stopping rule (evaluations, seconds, stall or target)");
      const ParticleFile rf = read_particle(a->reference);
      const Particle ref = normalised(rf.particle);
      const optimize::ReferenceHistogram h = reference_histogram(ref, a->reference, a->bins);
      optimize::ShapeOptions so;
      so.n = a->n;
      // Enough rays that the training histogram's noise (Fibonacci sets under a rotation) stays
      // well below the 0.5 % target: with 2e5 the held-out error ran 0.1-0.2 % above the training
      // error; 8e5 closed the gap at N >= 80. Small N has large cones, so fewer rays keep the
      // evaluation rate up (each trial visits ~rays/N directions).
      if (a->rays == 0) a->rays = std::clamp<std::uint64_t>(10000 * a->n, 200000, 800000);
      if (a->rays < 1000) throw InputError("--rays", "", "at least 1000 training directions");
      so.rays = a->rays;
      so.r_min = a->r_min;
      so.r_max = a->r_max;
      so.sink_max = a->sink_max;
      so.free_directions = a->free_directions;
      // Several starts (seeds derived from --seed) compete for the first 40 % of a time budget;
      // the best two continue: a few random starts avoid most of the poor basins a single one
      // can fall into. Without a time budget, or when resuming, one start.
      const bool resuming = !a->checkpoint.empty() && std::filesystem::exists(a->checkpoint);
      nlohmann::json cj;
      if (resuming) {
        try {
          cj = nlohmann::json::parse(read_text(a->checkpoint));
        } catch (const nlohmann::json::exception& e) {
          throw InputError(a->checkpoint, "", std::string("malformed checkpoint: ") + e.what());
        }
        if (!cj.is_object() || !cj.contains("run_seed") || !cj["run_seed"].is_number_unsigned())
          throw InputError(a->checkpoint, "run_seed", "checkpoint was written by a different run (no run seed)");
      }
      const std::uint64_t starts = (a->max_seconds > 0 && !resuming) ? a->starts : 1;
      std::signal(SIGINT, on_signal);  // from here on an interrupt stops cleanly
      std::signal(SIGTERM, on_signal);
      std::uint64_t chosen = 0, second = 0;
      std::unique_ptr<optimize::HroState> head_start, runner_up;
      double start_seconds = 0;
      std::uint64_t start_evals = 0;
      if (starts > 1) {
        // The starts run concurrently (TBB, one per worker): 40 % of the budget in wall time,
        // each start getting its share of the machine's threads.
        const auto w0 = std::chrono::steady_clock::now();
        const double threads = double(tbb::this_task_arena::max_concurrency());
        const bool spare_thread = threads >= 2;
        const double per_start = 0.4 * a->max_seconds * std::min(threads, double(starts)) / double(starts);
        std::vector<optimize::HroState> results(starts);
        tbb::parallel_for(std::uint64_t(0), starts, [&](std::uint64_t i) {
          optimize::ShapeProblem trial(h, so, a->seed * 1000003 + i);
          optimize::HroOptions ho;
          ho.seed = a->seed * 1000003 + i;
          ho.max_seconds = per_start;
          ho.refresh_evals = a->refresh;
          ho.stop = &g_stop;
          results[i] = optimize::heuristic_random_optimize(trial, ho).state;
        });
        start_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        for (std::uint64_t i = 0; i < starts; ++i) {
          start_evals += results[i].evals;
          if (results[i].goal < results[chosen].goal) chosen = i;
        }
        head_start = std::make_unique<optimize::HroState>(results[chosen]);
        // The second-best start continues too, on the other thread, and the better one is kept:
        // otherwise a core idles for the remaining 60 % while one chain finishes.
        second = chosen == 0 ? 1 : 0;
        for (std::uint64_t i = 0; i < starts; ++i)
          if (i != chosen && results[i].goal < results[second].goal) second = i;
        if (spare_thread) runner_up = std::make_unique<optimize::HroState>(results[second]);
      }
      // The chain that continues: the chosen start's seed, or the checkpoint's.
      std::uint64_t run_seed = resuming ? cj["run_seed"].get<std::uint64_t>()
                                        : (starts > 1 ? a->seed * 1000003 + chosen : a->seed);
      auto problem_ptr = std::make_unique<optimize::ShapeProblem>(h, so, run_seed);
      optimize::ShapeProblem& problem0 = *problem_ptr;
      const nlohmann::json params = {{"n", a->n}, {"bins", a->bins}, {"rays", a->rays}, {"refresh", a->refresh},
                                     {"r_min", problem0.r_min()}, {"r_max", problem0.r_max()},
                                     {"sink_max", problem0.sink_max()}, {"free_directions", a->free_directions},
                                     {"reference", particle_to_json(rf)}};
      std::unique_ptr<optimize::HroState> resume;
      // Wall time and evaluations spent on the starts beyond the chosen chain's own.
      double lost_seconds = head_start ? start_seconds - head_start->seconds : 0.0;
      std::uint64_t lost_evals = head_start ? start_evals - head_start->evals : 0;
      if (head_start) {
        resume = std::move(head_start);
        if (a->refresh && resume->evals >= a->refresh) problem0.refresh(resume->evals / a->refresh);
      }
      if (resuming) {
        if (cj.value("format", "") != "qsphere-checkpoint/1" || cj["parameters"] != params || cj["seed"] != a->seed)
          throw InputError(a->checkpoint, "", "checkpoint was written by a different run (reference, options or seed)");
        resume = std::make_unique<optimize::HroState>(state_from(cj["state"]));
        // Each refresh depends only on its epoch: restore the rays of the epoch in progress.
        if (a->refresh && resume->evals >= a->refresh) problem0.refresh(resume->evals / a->refresh);
      }
      optimize::HroOptions ho;
      ho.seed = run_seed;
      ho.max_evals = a->max_evals ? a->max_evals : std::numeric_limits<std::uint64_t>::max();
      ho.max_seconds = a->max_seconds > 0 ? std::max(1e-3, a->max_seconds - lost_seconds) : 0.0;
      ho.target = a->target > 0 ? a->target : -INFINITY;
      ho.stall_evals = a->stall;
      ho.refresh_evals = a->refresh;
      ho.stop = &g_stop;
      Progress bar("optimize N=" + std::to_string(a->n), g);
      const auto t0 = std::chrono::steady_clock::now();
      ho.progress = [&](std::uint64_t evals, double) {
        if (a->max_seconds > 0)
          bar.update(std::uint64_t(1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()),
                     std::uint64_t(1000 * a->max_seconds));
        else if (a->max_evals)
          bar.update(evals, a->max_evals);
      };
      optimize::HroResult r;
      if (runner_up) {
        const std::uint64_t seed2 = a->seed * 1000003 + second;
        auto problem2 = std::make_unique<optimize::ShapeProblem>(h, so, seed2);
        if (a->refresh && runner_up->evals >= a->refresh) problem2->refresh(runner_up->evals / a->refresh);
        optimize::HroOptions ho2 = ho;
        ho2.seed = seed2;
        ho2.progress = {};
        const double lost2 = start_seconds - runner_up->seconds;
        ho2.max_seconds = std::max(1e-3, a->max_seconds - lost2);
        optimize::HroResult r2;
        const std::uint64_t before = resume->evals + runner_up->evals;
        tbb::parallel_invoke([&] { r = optimize::heuristic_random_optimize(*problem_ptr, ho, resume.get()); },
                             [&] { r2 = optimize::heuristic_random_optimize(*problem2, ho2, runner_up.get()); });
        const std::uint64_t all_evals = start_evals + r.state.evals + r2.state.evals - before;
        if (r2.state.goal < r.state.goal) {
          std::swap(r, r2);
          problem_ptr = std::move(problem2);
          run_seed = seed2;
          chosen = second;
          lost_seconds = lost2;
        }
        lost_evals = all_evals - r.state.evals;
      } else {
        r = optimize::heuristic_random_optimize(*problem_ptr, ho, resume.get());
      }
      optimize::ShapeProblem& problem = *problem_ptr;
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      if (r.stop_reason == "interrupted") {
        if (a->checkpoint.empty()) {
          std::fprintf(stderr, "qsphere: interrupted; nothing written (use --checkpoint to resume)\n");
        } else {
          const nlohmann::json ck = {{"format", "qsphere-checkpoint/1"}, {"parameters", params}, {"seed", a->seed},
                                     {"run_seed", run_seed},
                                     {"state", state_json(r.state)}};
          write_file_atomic(a->checkpoint, ck.dump() + "\n");
          std::fprintf(stderr, "qsphere: interrupted after %llu evaluations; state saved to %s\n",
                       (unsigned long long)r.state.evals, a->checkpoint.c_str());
        }
        return 130;
      }
      // Held out: the exact histogram of the result on the reference's bins.
      ParticleFile out;
      out.particle = problem.particle();
      ExactOptions eo;
      eo.bins = a->bins;
      eo.range = std::make_pair(h.edges.front(), h.edges.back());
      const ExactProfile e = exact_profile(out.particle, eo);
      double rmin = INFINITY;
      for (const auto& s : out.particle.spheres) rmin = std::min(rmin, s.radius);
      const double held_out = histogram_l1(h.p, e.solid_angle.p);
      out.meta = {{"generator", "hro-shape"},
                  {"parameters", {{"n", a->n}, {"bins", a->bins}, {"rays", a->rays}, {"refresh", a->refresh},
                                  {"r_min", problem.r_min()}, {"r_max", problem.r_max()}, {"sink_max", problem.sink_max()},
                                  {"free_directions", a->free_directions}, {"max_evals", a->max_evals},
                                  {"max_seconds", a->max_seconds}, {"target", a->target}, {"stall", a->stall},
                                  {"starts", starts}, {"chosen_start", chosen}, {"run_seed", run_seed}}},
                  {"reference", a->reference},
                  {"bin_edges", h.edges},
                  {"p_reference", h.p},
                  {"seed", a->seed},
                  {"rng", optimize::kHroGenerator},
                  {"goal", r.state.goal},
                  {"histogram_error_training_percent", 100 * r.state.goal},
                  {"histogram_error_heldout_percent", 100 * held_out},
                  {"heldout_method", "exact band areas (profile --exact)"},
                  {"z_max", e.z_max},
                  {"z_mean", e.solid_angle.z_mean},
                  {"z_median", e.solid_angle.z_median},
                  {"radial_graph", e.graph.radial_graph},
                  {"dent_within_radii", e.z_max <= rmin},
                  {"evaluations", r.state.evals},
                  {"accepted", r.state.accepted},
                  {"stop_reason", r.stop_reason},
                  {"evaluations_all_starts", r.state.evals + lost_evals},
                  {"time_s", r.state.seconds + lost_seconds},
                  {"version", kVersion}};
      write_file_atomic(a->output, particle_to_json(out));
      if (!a->checkpoint.empty()) std::filesystem::remove(a->checkpoint);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "wrote %s: N = %zu, histogram error %.3f %% held out (exact), %.3f %% on the training rays;\n"
                    "z_max %.5f, z_mean %.5f, z_median %.5f; %llu evaluations (%llu accepted) in %.1f s, stopped on %s%s\n",
                    a->output.c_str(), a->n, 100 * held_out, 100 * r.state.goal, e.z_max, e.solid_angle.z_mean,
                    e.solid_angle.z_median, (unsigned long long)r.state.evals, (unsigned long long)r.state.accepted,
                    r.state.seconds + lost_seconds, r.stop_reason.c_str(),
                    e.graph.radial_graph ? "" : ("\nwarning: " + e.graph.summary()).c_str());
      write_stdout(buf);
      return 0;
    };
  });
}

void add_table1(CLI::App& app, const GlobalOptions&, Action& action) {
  auto* cmd = app.add_subcommand("table1", "the paper's Table 1, recomputed from particle files");
  cmd->footer(
      "Columns: N, z_max, z_mean and z_median (x1e-2 R, exact), and the histogram error 100 g %\n"
      "against the first file (the reference), exact, on its bins (--bins, or the bin edges stored\n"
      "by `optimize` in the second file). The paper's published values (data/paper/table1.csv) are\n"
      "printed beside ours.");
  struct Args {
    std::vector<std::string> files;
    std::string format = "md", paper = std::string(QSPHERE_DATA_DIR) + "/paper/table1.csv", csv;
    int bins = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("files", a->files, "reference then a, b, c, d")->required()->expected(1, 26);
  cmd->add_option("--format", a->format, "md | csv")->capture_default_str()->check(CLI::IsMember({"md", "csv"}));
  cmd->add_option("--bins", a->bins, "histogram bins (default: the optimiser's, else 20)");
  cmd->add_option("--paper", a->paper, "published values (CSV)")->capture_default_str();
  cmd->add_option("--csv", a->csv, "also write the table as CSV to this file (one exact computation for both)");
  cmd->callback([a, &action] {
    action = [a] {
      std::vector<ParticleFile> pf;
      for (const auto& f : a->files) pf.push_back(read_particle(f));
      int bins = a->bins;
      if (bins <= 0 && pf.size() > 1 && pf[1].meta.contains("parameters") && pf[1].meta["parameters"].contains("bins"))
        bins = pf[1].meta["parameters"]["bins"];
      if (bins <= 0) bins = 20;
      // Published values: sample,n,z_max_1e2,z_mean_1e2,z_median_1e2,histogram_error_percent.
      std::vector<std::vector<std::string>> paper = parse_csv(read_text(a->paper));
      if (!paper.empty()) paper.erase(paper.begin());  // the header
      for (auto& row : paper) row.resize(6);
      std::vector<double> ref_p, edges;
      std::ostringstream md, csv;
      md << "| sample | N | z_max ×10⁻² (ours / paper) | z_mean ×10⁻² (ours / paper) | z_median ×10⁻² (ours / paper) | histogram error % (ours / paper) |\n"
         << "|---|---:|---:|---:|---:|---:|\n";
      csv << "sample,file,n,z_max_1e2,z_mean_1e2,z_median_1e2,histogram_error_percent,paper_z_max_1e2,paper_z_mean_1e2,paper_z_median_1e2,paper_histogram_error_percent\n";
      for (std::size_t i = 0; i < pf.size(); ++i) {
        const Particle p = normalised(pf[i].particle);
        ExactOptions eo;
        eo.bins = bins;
        if (i > 0) eo.range = std::make_pair(edges.front(), edges.back());
        const ExactProfile e = exact_profile(p, eo);
        if (!e.graph.radial_graph) throw InputError(a->files[i], "outer surface", e.graph.summary());
        if (i == 0) {
          ref_p = e.solid_angle.p;
          edges = e.edges;
        }
        const std::string name = i == 0 ? "reference" : std::string(1, char('a' + i - 1));
        const std::vector<std::string> none(6, "");
        const std::vector<std::string>& pp = i < paper.size() ? paper[i] : none;
        char buf[512];
        const double herr = i == 0 ? NAN : 100 * histogram_l1(ref_p, e.solid_angle.p);
        auto ours = [](double v) {
          char b[32];
          std::snprintf(b, sizeof b, std::isnan(v) ? "–" : "%.2f", v);
          return std::string(b);
        };
        auto theirs = [](const std::string& s) { return s.empty() ? std::string("–") : s; };
        std::snprintf(buf, sizeof buf, "| %s | %zu | %s / %s | %s / %s | %s / %s | %s / %s |\n", name.c_str(),
                        p.spheres.size(), ours(100 * e.z_max).c_str(), theirs(pp[2]).c_str(),
                        ours(100 * e.solid_angle.z_mean).c_str(), theirs(pp[3]).c_str(),
                        ours(100 * e.solid_angle.z_median).c_str(), theirs(pp[4]).c_str(), ours(herr).c_str(),
                        theirs(pp[5]).c_str());
        md << buf;
        std::snprintf(buf, sizeof buf, "%s,%s,%zu,%.6f,%.6f,%.6f,%s,%s,%s,%s,%s\n", name.c_str(), a->files[i].c_str(),
                        p.spheres.size(), 100 * e.z_max, 100 * e.solid_angle.z_mean, 100 * e.solid_angle.z_median,
                        std::isnan(herr) ? "" : std::to_string(herr).c_str(), pp[2].c_str(), pp[3].c_str(),
                        pp[4].c_str(), pp[5].c_str());
        csv << buf;
      }
      if (!a->csv.empty()) write_file_atomic(a->csv, csv.str());
      write_stdout(a->format == "md" ? md.str() : csv.str());
      return 0;
    };
  });
}

}  // namespace qsphere::cli
