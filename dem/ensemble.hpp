// Impact ensembles: orientation i is a pure function of (seed, i), impacts run in parallel and
// land in index order, so results are identical whatever the thread count. SI units.
// Thread-safety: run_ensemble is reentrant; `progress` is called on the calling thread.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "dem/impact.hpp"

namespace qsphere::dem {

enum class OrientationSampling {
  uniform,       ///< Haar-random rotations (uniform on SO(3)); the default
  paper_angles,  ///< the paper's φ ∈ U[0, π], ψ ∈ U[0, 2π] (not uniform on the sphere)
};

/// Orientation `i` (world_from_body) of the ensemble with `seed`.
Eigen::Quaterniond ensemble_orientation(OrientationSampling how, std::uint64_t seed, std::uint64_t i);

/// Runs one impact per orientation, in parallel (TBB); result i belongs to orientation i.
/// `progress(done, total)` is called between chunks when given.
std::vector<ImpactResult> run_ensemble(const ImpactEngine& engine, std::span<const Eigen::Quaterniond> orientations,
                                       const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Mean, sample standard deviation and the half-width of the 95 % confidence interval of the
/// mean (Student t with n − 1 degrees of freedom) of `x`, and its range; sd and ci95 are 0 for n < 2.
struct Statistic {
  double mean = 0, sd = 0, ci95 = 0, min = 0, max = 0;
  std::size_t n = 0;
};
Statistic describe(std::span<const double> x);

/// The two-sample Kolmogorov–Smirnov distance sup_x |F_a(x) − F_b(x)| of the empirical CDFs of
/// a and b (0 when either is empty).
double ks_distance(std::span<const double> a, std::span<const double> b);

/// Counts of `x` in `bins` equal bins over [lo, hi] (the last bin closed); values outside dropped.
struct Histogram {
  std::vector<double> edges;
  std::vector<std::uint64_t> counts;
};
Histogram histogram(std::span<const double> x, double lo, double hi, std::size_t bins);

}  // namespace qsphere::dem
