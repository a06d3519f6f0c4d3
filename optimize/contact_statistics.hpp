// What a wall sees of a particle: the support statistics of its owner regions with, on each
// region, the single-contact impact predicted for a scene (dem/single_contact.hpp), integrated
// exactly under the scene's orientation measure, and the first-order multi-contact probability.
// Geometry /R (the normalised particle), forces in N, times in s; the scene's options are the
// engine's (body frame about the centre of mass, SI). Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "dem/impact.hpp"
#include "dem/single_contact.hpp"
#include "geometry/statistics/support_statistics.hpp"

namespace qsphere::optimize {

struct ContactStatisticsOptions {
  Measure measure = Measure::SolidAngle;
  int bins = 40;         ///< support-depth, contact-radius and F_max histogram bins
  double tol = 1e-10;    ///< error budget of the exact integrals
  /// Directions (the measure's lattice) on which the multi-contact criterion is evaluated: its
  /// region is bounded by curves, not circles, so its probability is sampled.
  std::uint64_t multi_contact_directions = 200000;
};

struct ContactStatistics {
  SupportStatistics support;
  std::vector<double> radius_edges, radius_p;  ///< the owner radius distribution, /R
  double f_max_mean = 0, f_max_std = 0, t_contact_mean = 0, t_contact_std = 0;  ///< N, s
  std::vector<double> f_max_edges, f_max_p;
  bool f_max_histogram_exact = true;  ///< false for the full inertia tensor (not zonal): sampled
  double multi_contact_probability = 0;
  std::uint64_t multi_contact_directions = 0;
};

/// Exact statistics of `regions` (the normalised particle whose subspheres, in the same order,
/// are `engine.spheres` in the engine's frame) for the single-contact impacts of `engine`.
ContactStatistics contact_statistics(const SupportRegions& regions, const dem::ImpactOptions& engine,
                                     const ContactStatisticsOptions& options);

/// Which single-contact prediction a distribution is of.
enum class ContactQuantity { f_max, t_contact };

/// The probabilities of the bins between `edges` (ascending, N or s; a value outside falls in no
/// bin) of the predicted single-contact F_max or T_c under options.measure: exact for `none` and
/// `isotropic` rotation (zonal on each region), else from options.multi_contact_directions
/// lattice directions.
std::vector<double> contact_distribution(const SupportRegions& regions, const dem::ImpactOptions& engine, ContactQuantity q,
                                         const std::vector<double>& edges, const ContactStatisticsOptions& options);

/// The same estimated from `count` directions of the measure's lattice, or Monte Carlo directions
/// from `seed` (every value a sample mean).
ContactStatistics sampled_contact_statistics(const Particle& normalised_particle, const dem::ImpactOptions& engine,
                                             const ContactStatisticsOptions& options, std::uint64_t count,
                                             std::optional<std::uint64_t> seed = std::nullopt);

/// The first-order multi-contact criterion for direction d of the normalised particle `p`: the
/// owner's single contact, and whether another subsphere's support gap is within its reach.
/// `scale`: metres per unit of p (the scene's R). O(N).
bool multi_contact_at(const Particle& p, const dem::ImpactOptions& engine, const dem::ContactBody& body,
                      const Eigen::Vector3d& d, double scale);

}  // namespace qsphere::optimize
