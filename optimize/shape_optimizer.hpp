// The optimisation of a statistically similar particle (the paper's section 3), or of an
// impact-equivalent one (a contact goal from a scene), as a library call: the reference's exact histogram, threshold-accepting heuristic random search on a ray
// schedule, optional independent chains, resuming from a checkpoint, and the exact held-out check
// of the result. Normalised units (R = 1). Thread-safety: optimize_shape is reentrant; it runs its
// chains on the calling thread's TBB arena; `stop` may be set from any thread (or a signal handler).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "dem/scene.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_checkpoint.hpp"
#include "optimize/shape_problem.hpp"

namespace qsphere::optimize {

/// The reference's exact solid-angle histogram on `bins` equal bins over [0, z_max] and its
/// generation parameters (mean radius, count, depth band), all /R. Throws GeometryError (naming
/// ref.source()) unless its outer boundary is a closed radial graph.
ReferenceHistogram reference_histogram(const ParticleGeometry& ref, int bins);

/// The default training directions at the end of the ray schedule (4e5) and at its start (5e4),
/// the same for every N today (the argument keeps the interface for an N-dependent rule).
/// Measured on the study's reference, one thread, 5 s: a fixed 1e5 rays with greedy acceptance
/// left a worst held-out error of 1.51 % over the 12 runs (the search fits the sample's noise);
/// the schedule 5e4 → 4e5 gives the early speed and the final precision (README, "The optimiser
/// in 5 s").
std::uint64_t default_training_rays(std::size_t n);
std::uint64_t default_start_rays(std::size_t n);

struct ShapeOptimizeOptions {
  /// N, bounds, free directions; rays = 0 takes default_training_rays(N), rays_start = 0
  /// default_start_rays(N) (capped at rays)
  ShapeOptions shape;
  std::uint64_t seed = 1;         ///< every random choice derives from it
  std::uint64_t max_evals = 0;    ///< evaluation budget (0: none)
  double max_seconds = 10;        ///< time budget, s (0: none; with one, results depend on the machine)
  double target = 0;              ///< stop once the training goal is ≤ this (0: off)
  std::uint64_t stall = 0;        ///< stop after this many evaluations without improvement (0: off)
  std::uint64_t refresh = 1000;   ///< redraw the training rays every this many evaluations (0: never)
  /// Threshold accepting's initial slack in goal units (HroOptions::threshold), falling to 0 over
  /// the budget. 5e-4 (0.05 % of histogram error) measured best of 0, 5e-4, 1e-3, 2e-3: worst
  /// held-out errors 1.24, 0.38, 0.46, 0.45 % over the 12 runs (README, `qsphere optimize`).
  /// Without a budget (stall or target only) the search is greedy on the final rays.
  double threshold = 5e-4;
  /// Independent chains (seeds seed·1000003 + i) from different starts, each running the whole
  /// schedule; they share the threads (each gets the budget × min(threads, starts)/starts) and
  /// the one with the smallest exact error is kept. One chain without a time budget or when
  /// resuming (the result is then the same on any machine and thread count).
  std::uint64_t starts = 1;
  /// The contact goal (null or match = depth: the depth histogram alone, today's search, bit for bit).
  std::shared_ptr<const ContactMatch> contact;
  const std::atomic<bool>* stop = nullptr;  ///< set to stop cleanly (the result is then interrupted)
  /// Called from the first chain with the fraction of the budget done, in [0, 1].
  std::function<void(double)> progress;
  /// Beside progress, when set: the first chain's evaluations and its best goal so far.
  std::function<void(std::uint64_t evals, double goal)> best;
};

/// The contact goal of `scene` against the normalised `reference` (whose depth histogram is `h`)
/// for candidates under `shape`'s bounds, on `directions` training directions of the scene's
/// orientation measure (an orientation file counts as uniform). Throws InputError naming the
/// scene for mass = "solid": a mass model that changes with every trial has no fixed body.
std::shared_ptr<const ContactMatch> contact_match(const dem::Scene& scene, const Particle& reference,
                                                  const ReferenceHistogram& h, const ShapeOptions& shape, Match match,
                                                  double weight, std::uint64_t directions = 100000);

struct ShapeOptimizeResult {
  bool interrupted = false;  ///< stopped by `stop`: only `checkpoint` is meaningful
  ShapeCheckpoint checkpoint;
  Particle particle;         ///< the best point found (R = 1)
  HroState state;            ///< of the chain that was kept
  std::string stop_reason;   ///< "evaluations", "time", "target", "stall", "interrupted"
  std::uint64_t starts = 1, chosen_start = 0, run_seed = 0, rays = 0, rays_start = 0;
  std::uint64_t evaluations_all_starts = 0;
  double time_s = 0;         ///< wall time of the whole search, starts included
  double r_min = 0, r_max = 0, sink_max = 0;  ///< the bounds in use
  ExactProfile heldout;      ///< exact statistics of the result on the reference's bins
  double heldout_error = 0;  ///< Σ_j |p_ref,j − p_j| on those bins (exact band areas)
  double training_depth = 0;    ///< g_depth of the result on the last training rays
  double training_contact = 0;  ///< g_contact on the last training directions (contact goal only)
  std::optional<ContactHeldOut> contact_heldout;  ///< the exact contact statistics (contact goal only)
};

/// Optimises an N-subsphere particle whose depth histogram matches `ref`. `resume` continues an
/// interrupted run (its checkpoint); the caller checks that it belongs to the same options.
/// Throws InputError ("ShapeOptimizeOptions") for a run with no stopping rule, under 1000 rays,
/// a negative threshold or no start.
ShapeOptimizeResult optimize_shape(const ReferenceHistogram& ref, ShapeOptimizeOptions o,
                                   const ShapeCheckpoint* resume, const EmbreeDevice& device);

}  // namespace qsphere::optimize
