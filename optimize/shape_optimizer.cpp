// The multi-start driver of the statistically-similar-particle search. Normalised units.
// Thread-safety: see the header; no global state (the stop flag is the caller's).
#include "optimize/shape_optimizer.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "geometry/error.hpp"

namespace qsphere::optimize {

ReferenceHistogram reference_histogram(const ParticleGeometry& ref, int bins) {
  ref.require_radial_graph("the reference's histogram needs a closed radial graph");
  ExactOptions eo;
  eo.bins = bins;
  const ExactProfile e = exact_profile(ref, eo);
  const Particle& p = ref.normalised();
  ReferenceHistogram h;
  h.edges = e.edges;
  h.p = e.solid_angle.p;
  h.n = p.spheres.size();
  double rsum = 0, depth = 0;
  for (const auto& s : p.spheres) {
    rsum += s.radius;
    depth = std::max(depth, 1.0 - (s.centre.norm() + s.radius) / p.enveloping_radius);
  }
  h.radius = rsum / double(h.n) / p.enveloping_radius;
  h.depth = std::max(depth, 1e-3);
  return h;
}

std::uint64_t default_training_rays(std::size_t n) { return std::clamp<std::uint64_t>(10000 * n, 200000, 800000); }

ShapeOptimizeResult optimize_shape(const ReferenceHistogram& h, ShapeOptimizeOptions o, const ShapeCheckpoint* resume,
                                   const EmbreeDevice& device) {
  require(o.max_evals > 0 || o.max_seconds > 0 || o.stall > 0 || o.target > 0, "ShapeOptimizeOptions", "max_evals",
          "give at least one stopping rule (evaluations, seconds, stall or target)");
  if (o.shape.rays == 0) o.shape.rays = default_training_rays(o.shape.n);
  require(o.shape.rays >= 1000, "ShapeOptimizeOptions", "rays", "at least 1000 training directions");
  const ShapeOptions& so = o.shape;
  ShapeOptimizeResult out;
  out.rays = so.rays;
  // Several starts (seeds derived from the seed) compete for the first 40 % of a time budget; the
  // best two continue: a few random starts avoid most of the poor basins a single one can fall
  // into. Without a time budget, or when resuming, one start.
  const std::uint64_t starts = (o.max_seconds > 0 && !resume) ? o.starts : 1;
  out.starts = starts;
  std::uint64_t chosen = 0, second = 0;
  std::unique_ptr<HroState> head_start, runner_up;
  double start_seconds = 0;
  std::uint64_t start_evals = 0;
  if (starts > 1) {
    // The starts run concurrently (TBB, one per worker): 40 % of the budget in wall time, each
    // start getting its share of the machine's threads.
    const auto w0 = std::chrono::steady_clock::now();
    const double threads = double(tbb::this_task_arena::max_concurrency());
    const bool spare_thread = threads >= 2;
    const double per_start = 0.4 * o.max_seconds * std::min(threads, double(starts)) / double(starts);
    std::vector<HroState> results(starts);
    tbb::parallel_for(std::uint64_t(0), starts, [&](std::uint64_t i) {
      ShapeProblem trial(h, so, o.seed * 1000003 + i);
      HroOptions ho;
      ho.seed = o.seed * 1000003 + i;
      ho.max_seconds = per_start;
      ho.refresh_evals = o.refresh;
      ho.stop = o.stop;
      results[i] = heuristic_random_optimize(trial, ho).state;
    });
    start_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    for (std::uint64_t i = 0; i < starts; ++i) {
      start_evals += results[i].evals;
      if (results[i].goal < results[chosen].goal) chosen = i;
    }
    head_start = std::make_unique<HroState>(results[chosen]);
    // The second-best start continues too, on the other thread, and the better one is kept:
    // otherwise a core idles for the remaining 60 % while one chain finishes.
    second = chosen == 0 ? 1 : 0;
    for (std::uint64_t i = 0; i < starts; ++i)
      if (i != chosen && results[i].goal < results[second].goal) second = i;
    if (spare_thread) runner_up = std::make_unique<HroState>(results[second]);
  }
  // The chain that continues: the chosen start's seed, or the checkpoint's.
  std::uint64_t run_seed = resume ? resume->run_seed : (starts > 1 ? o.seed * 1000003 + chosen : o.seed);
  auto problem_ptr = std::make_unique<ShapeProblem>(h, so, run_seed);
  std::unique_ptr<HroState> from;
  // Wall time and evaluations spent on the starts beyond the chosen chain's own.
  double lost_seconds = head_start ? start_seconds - head_start->seconds : 0.0;
  std::uint64_t lost_evals = head_start ? start_evals - head_start->evals : 0;
  if (head_start) from = std::move(head_start);
  if (resume) from = std::make_unique<HroState>(resume->state);
  // Each refresh depends only on its epoch: restore the rays of the epoch in progress.
  if (from && o.refresh && from->evals >= o.refresh) problem_ptr->refresh(from->evals / o.refresh);
  HroOptions ho;
  ho.seed = run_seed;
  ho.max_evals = o.max_evals ? o.max_evals : std::numeric_limits<std::uint64_t>::max();
  ho.max_seconds = o.max_seconds > 0 ? std::max(1e-3, o.max_seconds - lost_seconds) : 0.0;
  ho.target = o.target > 0 ? o.target : -INFINITY;
  ho.stall_evals = o.stall;
  ho.refresh_evals = o.refresh;
  ho.stop = o.stop;
  const auto t0 = std::chrono::steady_clock::now();
  if (o.progress)
    ho.progress = [&](std::uint64_t evals, double) {
      if (o.max_seconds > 0)
        o.progress(std::min(1.0, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / o.max_seconds));
      else if (o.max_evals)
        o.progress(std::min(1.0, double(evals) / double(o.max_evals)));
    };
  HroResult r;
  if (runner_up) {
    const std::uint64_t seed2 = o.seed * 1000003 + second;
    auto problem2 = std::make_unique<ShapeProblem>(h, so, seed2);
    if (o.refresh && runner_up->evals >= o.refresh) problem2->refresh(runner_up->evals / o.refresh);
    HroOptions ho2 = ho;
    ho2.seed = seed2;
    ho2.progress = {};
    const double lost2 = start_seconds - runner_up->seconds;
    ho2.max_seconds = std::max(1e-3, o.max_seconds - lost2);
    HroResult r2;
    const std::uint64_t before = from->evals + runner_up->evals;
    tbb::parallel_invoke([&] { r = heuristic_random_optimize(*problem_ptr, ho, from.get()); },
                         [&] { r2 = heuristic_random_optimize(*problem2, ho2, runner_up.get()); });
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
    r = heuristic_random_optimize(*problem_ptr, ho, from.get());
  }
  const ShapeProblem& problem = *problem_ptr;
  out.run_seed = run_seed;
  out.chosen_start = chosen;
  out.state = r.state;
  out.stop_reason = r.stop_reason;
  out.r_min = problem.r_min();
  out.r_max = problem.r_max();
  out.sink_max = problem.sink_max();
  out.evaluations_all_starts = r.state.evals + lost_evals;
  out.time_s = r.state.seconds + lost_seconds;
  auto stopped = [&] { return r.stop_reason == "interrupted" || (o.stop && o.stop->load()); };
  if (stopped()) {  // a stop after the search still counts: resuming only redoes the check below
    out.interrupted = true;
    out.checkpoint = {run_seed, r.state};
    return out;
  }
  // Held out: the exact histogram of the result on the reference's bins.
  out.particle = problem.particle();
  const ParticleGeometry result(out.particle, device, "the optimised particle");
  ExactOptions eo;
  eo.bins = int(h.p.size());
  eo.range = std::make_pair(h.edges.front(), h.edges.back());
  out.heldout = exact_profile(result, eo);
  out.heldout_error = 0;
  for (std::size_t j = 0; j < h.p.size() && j < out.heldout.solid_angle.p.size(); ++j)
    out.heldout_error += std::abs(h.p[j] - out.heldout.solid_angle.p[j]);
  if (stopped()) {
    out.interrupted = true;
    out.checkpoint = {run_seed, r.state};
  }
  return out;
}

}  // namespace qsphere::optimize
