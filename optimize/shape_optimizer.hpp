// The multi-start optimisation of a statistically similar particle (the paper's section 3) as a
// library call: the reference's exact histogram, independent starts under a time budget, the
// chains that continue, resuming from a checkpoint, and the exact held-out check of the result.
// Normalised units (R = 1). Thread-safety: optimize_shape is reentrant; it runs its starts on the
// calling thread's TBB arena; `stop` may be set from any thread (or a signal handler).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "geometry/exact_statistics.hpp"
#include "geometry/particle_geometry.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_problem.hpp"

namespace qsphere::optimize {

/// The reference's exact solid-angle histogram on `bins` equal bins over [0, z_max] and its
/// generation parameters (mean radius, count, depth band), all /R. Throws GeometryError (naming
/// ref.source()) unless its outer boundary is a closed radial graph.
ReferenceHistogram reference_histogram(const ParticleGeometry& ref, int bins);

/// The default number of training directions for N subspheres: 10000·N within [2e5, 8e5]. With
/// 2e5 the held-out error ran 0.1–0.2 % above the training error (the search fits the sample's
/// noise); 8e5 closed the gap at N ≥ 80, and small N, whose subspheres own large cones, keeps its
/// evaluation rate with fewer.
std::uint64_t default_training_rays(std::size_t n);

struct ShapeOptimizeOptions {
  ShapeOptions shape;             ///< N, bounds, free directions; rays = 0 takes default_training_rays(N)
  std::uint64_t seed = 1;         ///< every random choice derives from it
  std::uint64_t max_evals = 0;    ///< evaluation budget (0: none)
  double max_seconds = 55;        ///< time budget, s (0: none; with one, results depend on the machine)
  double target = 0;              ///< stop once the training goal is ≤ this (0: off)
  std::uint64_t stall = 0;        ///< stop after this many evaluations without improvement (0: off)
  std::uint64_t refresh = 4000;   ///< redraw the training rays every this many evaluations (0: never)
  /// Independent starts (seeds seed·1000003 + i) run concurrently for the first 40 % of a time
  /// budget; the best two continue, one per thread, and the better is kept. One start without a
  /// time budget or when resuming.
  std::uint64_t starts = 4;
  const std::atomic<bool>* stop = nullptr;  ///< set to stop cleanly (the result is then interrupted)
  /// Called from the continuing chain with the fraction of the budget done, in [0, 1].
  std::function<void(double)> progress;
};

/// Where an interrupted optimisation stands: the seed of the chain that continues and its state.
struct ShapeCheckpoint {
  std::uint64_t run_seed = 0;
  HroState state;
};

struct ShapeOptimizeResult {
  bool interrupted = false;  ///< stopped by `stop`: only `checkpoint` is meaningful
  ShapeCheckpoint checkpoint;
  Particle particle;         ///< the best point found (R = 1)
  HroState state;            ///< of the chain that was kept
  std::string stop_reason;   ///< "evaluations", "time", "target", "stall", "interrupted"
  std::uint64_t starts = 1, chosen_start = 0, run_seed = 0, rays = 0;
  std::uint64_t evaluations_all_starts = 0;
  double time_s = 0;         ///< wall time of the whole search, starts included
  double r_min = 0, r_max = 0, sink_max = 0;  ///< the bounds in use
  ExactProfile heldout;      ///< exact statistics of the result on the reference's bins
  double heldout_error = 0;  ///< Σ_j |p_ref,j − p_j| on those bins (exact band areas)
};

/// Optimises an N-subsphere particle whose depth histogram matches `ref`. `resume` continues an
/// interrupted run (its checkpoint); the caller checks that it belongs to the same options.
/// Throws InputError ("ShapeOptimizeOptions") for a run with no stopping rule or under 1000 rays.
ShapeOptimizeResult optimize_shape(const ReferenceHistogram& ref, ShapeOptimizeOptions o,
                                   const ShapeCheckpoint* resume, const EmbreeDevice& device);

}  // namespace qsphere::optimize
