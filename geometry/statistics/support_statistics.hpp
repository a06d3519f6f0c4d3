// The exact statistics of the support function over its owner regions (support.hpp): each
// owner's probability, the support depth's moments, median and histogram under the solid-angle
// measure or the paper's angles, with caller quantities integrated alongside; and their sampled
// estimate. Lengths /R. Thread-safety: pure functions (TBB inside, results independent of the
// thread count).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "geometry/statistics/support.hpp"

namespace qsphere {

/// A quantity whose level sets on region k are circles about `axis` (zonal): its bins are
/// intervals of c = axis·d, `levels` ascending in c, `bin[i]` the bin of (levels[i], levels[i+1])
/// (−1: none). With a zero axis the quantity is constant on the region, in bin `constant_bin`.
struct ZonalBins {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  std::vector<double> levels;
  std::vector<int> bin;
  int constant_bin = -1;
};

/// What a caller integrates with the support statistics, as functions of (owner k, unit d).
/// `smooth` is called from TBB tasks, concurrently: it must be thread-safe and start no TBB work
/// of its own (the caller's quadrature buffers are per thread).
struct OwnerQuantities {
  std::size_t width = 0;  ///< smooth values per call, integrated under the measure
  std::function<void(std::uint32_t k, const Eigen::Vector3d& d, double* out)> smooth;
  std::size_t bins = 0;   ///< bins of a zonal quantity, whose probabilities are exact
  std::function<ZonalBins(std::uint32_t k)> zonal;
};

struct SupportOptions {
  Measure measure = Measure::SolidAngle;
  int bins = 40;     ///< support-depth histogram bins over [min(0, depth_min), depth_max]
  double tol = 1e-10;  ///< error budget of the integrals (probabilities, /R for depths)
};

/// One subsphere that owns part of the support.
struct SupportOwner {
  std::uint32_t index = 0;  ///< position in the particle file
  double radius = 0;        ///< /R
  double solid_angle = 0;   ///< sr
  double probability = 0;   ///< under the measure
};

struct SupportStatistics {
  Measure measure = Measure::SolidAngle;
  std::vector<SupportOwner> owners;  ///< every region of positive measure, by index
  double probability_total = 0, solid_angle_total = 0;  ///< 1 and 4π up to the tolerance
  double depth_mean = 0, depth_median = 0, depth_min = 0, depth_max = 0;  ///< R − h(d), /R
  std::vector<double> depth_edges, depth_p;
  double radius_mean = 0;  ///< of the owner, /R
  std::vector<double> smooth;  ///< ∫ OwnerQuantities::smooth dμ, per value
  std::vector<double> zonal_p;  ///< probability of each zonal bin
  double error = 0;             ///< estimated bound on the error of the probabilities
  std::size_t arcs = 0, vertices = 0;
};

/// The exact statistics of the support under options.measure, with `extra` integrated alongside.
/// Throws InputError ("SupportOptions") for bins < 1 or tol ≤ 0.
SupportStatistics support_statistics(const SupportRegions& s, const SupportOptions& options,
                                     const OwnerQuantities& extra = {});

/// The same estimated from `count` directions of the measure's deterministic set (the sampler of
/// the sampled profile), or Monte Carlo directions from `seed`: owner frequencies, depth
/// statistics and the extras as sample means.
SupportStatistics sampled_support_statistics(const Particle& p, const SupportOptions& options, std::uint64_t count,
                                             const OwnerQuantities& extra = {},
                                             std::optional<std::uint64_t> seed = std::nullopt);

}  // namespace qsphere
