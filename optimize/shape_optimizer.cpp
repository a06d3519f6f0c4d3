// The driver of the statistically-similar-particle search (chains, schedules, held-out check). Normalised units.
// Thread-safety: see the header; no global state (the stop flag is the caller's).
#include "optimize/shape_optimizer.hpp"

#include <tbb/parallel_for.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "geometry/base/histogram.hpp"
#include "geometry/base/error.hpp"

namespace qsphere::optimize {

ReferenceHistogram reference_histogram(const ParticleGeometry& ref, int bins) {
  ref.require_radial_graph("the reference's histogram needs a closed radial graph");
  ExactOptions eo;
  eo.bins = bins;
  eo.medians = false;  // only the band probabilities are needed (bit for bit those of profile --exact)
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

std::shared_ptr<const ContactMatch> contact_match(const dem::Scene& scene, const Particle& reference,
                                                  const ReferenceHistogram& h, const ShapeOptions& shape, Match match,
                                                  double weight, std::uint64_t directions) {
  if (scene.mass_model == dem::MassModel::solid || scene.mass_model == dem::MassModel::shape)
    throw InputError(scene.source, scene.where("particle.mass"),
                     std::string("the contact goal needs a mass model that does not change with the shape (enveloping-sphere "
                                 "or given), not ") + dem::name(scene.mass_model));
  require(weight >= 0 && std::isfinite(weight), "ContactMatch", "weight", "must be finite and >= 0");
  auto m = std::make_shared<ContactMatch>();
  m->match = match;
  m->weight = weight;
  std::vector<dem::Subsphere> spheres;
  for (const auto& s : reference.spheres) spheres.push_back({s.centre, s.radius});
  ContactGoalOptions& o = m->options;
  o.engine = dem::impact_options(scene, spheres);
  o.scale = scene.scale;
  o.centre_of_mass = reference.spheres.front().centre * scene.scale - o.engine.spheres.front().centre;
  o.measure = scene.orientation == dem::OrientationSampling::paper_angles ? Measure::PaperAngles : Measure::SolidAngle;
  o.directions = directions;
  const ShapeBounds b = shape_bounds(h, shape);
  m->reference = contact_reference(support_regions(reference), o, b.r_min, b.r_max);
  return m;
}

std::uint64_t default_training_rays(std::size_t) { return 400000; }
std::uint64_t default_start_rays(std::size_t) { return 50000; }

namespace {
// One chain of the search: its own problem (start drawn from `seed`), optimiser and result.
struct Chain {
  std::uint64_t seed = 0;
  std::unique_ptr<ShapeProblem> problem;
  HroResult result;
};
}  // namespace

ShapeOptimizeResult optimize_shape(const ReferenceHistogram& h, ShapeOptimizeOptions o, const ShapeCheckpoint* resume,
                                   const EmbreeDevice& device) {
  require(o.max_evals > 0 || o.max_seconds > 0 || o.stall > 0 || o.target > 0, "ShapeOptimizeOptions", "max_evals",
          "give at least one stopping rule (evaluations, seconds, stall or target)");
  require(o.threshold >= 0 && std::isfinite(o.threshold), "ShapeOptimizeOptions", "threshold", "must be finite and >= 0");
  require(o.starts >= 1, "ShapeOptimizeOptions", "starts", "must be >= 1");
  if (o.shape.rays == 0) o.shape.rays = default_training_rays(o.shape.n);
  if (o.shape.rays_start == 0) o.shape.rays_start = std::min(o.shape.rays, default_start_rays(o.shape.n));
  require(o.shape.rays >= 1000 && o.shape.rays_start >= 1000, "ShapeOptimizeOptions", "rays",
          "at least 1000 training directions");
  // The schedules (threshold, rays) follow a budget; a run with only a stall or target rule has
  // none to follow, so it is greedy on the final rays throughout.
  const bool scheduled = o.max_evals > 0 || o.max_seconds > 0;
  if (!scheduled) {
    o.threshold = 0;
    o.shape.rays_start = o.shape.rays;
  }
  const ShapeOptions& so = o.shape;
  ShapeOptimizeResult out;
  out.rays = so.rays;
  out.rays_start = so.rays_start;
  // Independent chains from different starts, each running the whole schedule, sharing the
  // machine's threads; the one whose result is exactly closest to the reference is kept. One
  // chain without a time budget (so the result is the same on any machine) or when resuming.
  const std::uint64_t starts = (o.max_seconds > 0 && !resume) ? o.starts : 1;
  out.starts = starts;
  // The threads this call may use: its arena's, within any global limit (qsphere --threads).
  const double threads = double(std::min<std::size_t>(
      std::size_t(tbb::this_task_arena::max_concurrency()),
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
  std::vector<Chain> chains(starts);
  for (std::uint64_t i = 0; i < starts; ++i)
    chains[i].seed = resume ? resume->run_seed : (starts > 1 ? o.seed * 1000003 + i : o.seed);
  const auto w0 = std::chrono::steady_clock::now();
  tbb::parallel_for(std::uint64_t(0), starts, [&](std::uint64_t i) {
    Chain& c = chains[i];
    c.problem = std::make_unique<ShapeProblem>(h, so, c.seed, o.contact.get());
    // Each refresh depends only on its epoch and the progress it was made at: restore the rays
    // of the epoch in progress.
    if (resume && o.refresh && resume->state.evals >= o.refresh)
      c.problem->refresh(resume->state.evals / o.refresh, resume->state.refresh_progress);
    HroOptions ho;
    ho.seed = c.seed;
    ho.max_evals = o.max_evals ? o.max_evals : std::numeric_limits<std::uint64_t>::max();
    // Time shared among the chains when they outnumber the threads.
    ho.max_seconds = o.max_seconds > 0 ? o.max_seconds * std::min(threads, double(starts)) / double(starts) : 0.0;
    ho.target = o.target > 0 ? o.target : -INFINITY;
    ho.stall_evals = o.stall;
    ho.refresh_evals = o.refresh;
    ho.threshold = o.threshold;
    ho.stop = o.stop;
    if (o.progress && i == 0) {
      const auto t0 = std::chrono::steady_clock::now();
      const double budget = ho.max_seconds;
      ho.progress = [&o, t0, budget](std::uint64_t evals, double goal) {
        if (o.best) o.best(evals, goal);
        if (budget > 0)
          o.progress(std::min(1.0, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / budget));
        else if (o.max_evals)
          o.progress(std::min(1.0, double(evals) / double(o.max_evals)));
      };
    }
    c.result = heuristic_random_optimize(*c.problem, ho, resume ? &resume->state : nullptr);
  });
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  if (resume) out.time_s += resume->state.seconds;
  out.evaluations_all_starts = 0;
  for (const Chain& c : chains) out.evaluations_all_starts += c.result.state.evals;
  auto stopped = [&] { return o.stop && o.stop->load(); };
  std::uint64_t chosen = 0;
  for (std::uint64_t i = 1; i < starts; ++i)
    if (chains[i].result.state.goal < chains[chosen].result.state.goal) chosen = i;
  bool interrupted = stopped();
  for (const Chain& c : chains) interrupted = interrupted || c.result.stop_reason == "interrupted";
  if (interrupted) {  // a stop after the search still counts: resuming only redoes the check below
    out.interrupted = true;
    out.checkpoint = {chains[chosen].seed, chains[chosen].result.state};
    out.chosen_start = chosen;
    // The best point so far, unchecked (no held-out error): what a stopped run can still give.
    out.particle = chains[chosen].problem->particle();
    out.state = chains[chosen].result.state;
    out.stop_reason = "interrupted";
    return out;
  }
  // Held out: the exact histogram of each chain's result on the reference's bins (and with a
  // contact goal its exact contact statistics); the closest is kept (the exact goal is the
  // quantity the search estimates, so choosing on it is no leak).
  ExactOptions eo;
  eo.bins = int(h.p.size());
  eo.range = std::make_pair(h.edges.front(), h.edges.back());
  const bool contact = o.contact && o.contact->match != Match::depth;
  double best_goal = INFINITY;
  for (std::uint64_t i = 0; i < starts; ++i) {
    const Particle particle = chains[i].problem->particle();
    const ParticleGeometry result(particle, device, "the optimised particle");
    ExactProfile e = exact_profile(result, eo);
    const double error = histogram_l1(h.p, e.solid_angle.p);
    double goal = error;
    std::optional<ContactHeldOut> ch;
    if (contact) {
      ch = contact_heldout(o.contact->reference, o.contact->options, particle);
      goal = o.contact->match == Match::both ? error + o.contact->weight * ch->goal : ch->goal;
    }
    if (goal < best_goal) {
      best_goal = goal;
      chosen = i;
      out.particle = particle;
      out.heldout = std::move(e);
      out.heldout_error = error;
      out.contact_heldout = ch;
    }
  }
  const Chain& kept = chains[chosen];
  const HroResult& r = kept.result;
  const ShapeProblem& problem = *kept.problem;
  out.run_seed = kept.seed;
  out.chosen_start = chosen;
  out.state = r.state;
  out.stop_reason = r.stop_reason;
  out.r_min = problem.r_min();
  out.r_max = problem.r_max();
  out.sink_max = problem.sink_max();
  out.training_depth = problem.depth_goal();
  out.training_contact = problem.contact_goal();
  if (stopped()) {
    out.interrupted = true;
    out.checkpoint = {kept.seed, r.state};
  }
  return out;
}

}  // namespace qsphere::optimize
