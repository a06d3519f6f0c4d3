// The optimisation driver shared by `qsphere optimize` and the Python module: the options as the
// user gives them, checked once; the search (shape_optimizer); the result as a particle file whose
// meta records the run. Normalised units (R = 1). Thread-safety: one call per thread; `stop` may
// be set from any thread or a signal handler, `progress` is called from the first chain.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "geometry/rays/embree_device.hpp"
#include "geometry/model/particle_io.hpp"
#include "optimize/shape_checkpoint.hpp"
#include "optimize/shape_optimizer.hpp"

namespace qsphere::optimize {

/// What `qsphere optimize` takes, with its defaults; 0 selects the documented default for rays,
/// rays_start, r_min, r_max and sink_max, and switches off max_evals, max_seconds, target, stall.
struct ParticleOptimizeOptions {
  std::size_t n = 160;
  std::uint64_t seed = 1, rays = 0, rays_start = 0, max_evals = 0, stall = 0, refresh = 1000, starts = 1;
  int bins = 20;
  double max_seconds = 10, target = 0, r_min = 0, r_max = 0, sink_max = 0, threshold = 5e-4;
  bool free_directions = false;
  std::string match = "depth";  ///< depth (the paper's histogram) | contact (the wall's view) | both
  std::string scene;            ///< impact scene file (TOML) of the contact goal; only with contact or both
  double contact_weight = 1;    ///< W of g_depth + W g_contact (both only)
  std::uint64_t contact_directions = 100000;
  const std::atomic<bool>* stop = nullptr;  ///< set to stop cleanly: the result is then interrupted
  std::function<void(double)> progress;     ///< fraction of the budget done, in [0, 1]
  /// When set, beside progress: evaluations done and the best goal so far (the histogram error,
  /// training rays), for a progress line's figure.
  std::function<void(std::uint64_t evals, double goal)> best;
  /// Errors name options as flags ("--max-evals") with "--", as keywords ("max_evals") with "".
  std::string flag_prefix = "--";
};

struct ParticleOptimizeResult {
  bool interrupted = false;
  CheckpointFile checkpoint;  ///< identity and state: what a resume needs (interrupted runs)
  ParticleFile particle;      ///< the result with meta (generator, parameters, seed, errors, version)
  ShapeOptimizeResult run;    ///< the search's own record
  std::optional<ContactReference> contact_reference;  ///< contact goal only
};

/// The rules of `o` that need no file (ranges, a stopping rule, the contact options' pairing):
/// InputError naming the option, as optimize_particle raises them. Callers that read files check
/// these first.
void check_options(const ParticleOptimizeOptions& o);

/// Optimises an N-subsphere particle whose depth histogram (or contact statistics) match the
/// particle `reference` read from `reference_source` (a path; meta.reference). `resume`, when
/// given, continues an interrupted run and must belong to the same run (require_same_run, naming
/// `resume_source`). InputError naming the option ("--n", "--scene", …) for a broken rule.
ParticleOptimizeResult optimize_particle(const ParticleFile& reference, const std::string& reference_source,
                                         const ParticleOptimizeOptions& o, const EmbreeDevice& device,
                                         const CheckpointFile* resume = nullptr, const std::string& resume_source = {});

/// The lines `qsphere optimize` prints about a finished run written to `output`.
std::string optimize_report(const ParticleOptimizeResult& r, const std::string& output);

}  // namespace qsphere::optimize
