// Sampling estimates of the surface-depth statistics of a particle: z_mean, median, extremes,
// histogram p_j and ISO 25178 areal parameters of the depth field. All depths normalised by R.
// Directions are weighted by the chosen Measure. Thread-safety: pure function (TBB inside);
// the result does not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "geometry/model/direction_sampler.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/rays/radial_depth.hpp"

namespace qsphere {

/// The most directions a sampled profile casts: it keeps every depth (8 bytes) for the exact
/// sample median, so 1e9 rays need 8 GB.
inline constexpr std::uint64_t kMaxProfileRays = 1'000'000'000;

struct ProfileOptions {
  std::uint64_t rays = 1'000'000;
  int bins = 30;
  Measure measure = Measure::SolidAngle;
  bool random = false;      ///< false: deterministic Fibonacci-type set; true: seeded Monte Carlo
  std::uint64_t seed = 0;   ///< used when random
  std::optional<std::pair<double, double>> range;  ///< histogram range /R; default [0, z_max]
  /// Called between chunks of rays with (rays done, rays total); may be empty.
  std::function<void(std::uint64_t, std::uint64_t)> progress;
};

/// ISO 25178 areal parameters of the height η = z_mean − z (outward from the mean sphere), /R:
/// Sa = ⟨|η|⟩, Sq = ⟨η²⟩^½, Ssk = ⟨η³⟩/Sq³, Sku = ⟨η⁴⟩/Sq⁴, Sp = max η, Sv = −min η, Sz = Sp + Sv.
/// Ssk and Sku are NaN when Sq = 0.
struct Iso25178 {
  double Sa = 0, Sq = 0, Ssk = 0, Sku = 0, Sp = 0, Sv = 0, Sz = 0;
};

struct DepthProfile {
  std::uint64_t rays = 0;   ///< directions cast
  std::uint64_t holes = 0;  ///< directions meeting no subsphere (excluded from every statistic)
  double hole_fraction = 0; ///< holes / rays under the measure
  double z_mean = 0, z_median = 0, z_std = 0;
  double z_min = 0;          ///< exact: 1 − max_k(|X_k| + R_k)/R
  double z_max = 0;          ///< max of the sampled depth and the geometric deepest point
  double z_max_sampled = 0;  ///< largest sampled depth alone
  Eigen::Vector3d deepest_direction = Eigen::Vector3d::UnitZ();
  std::vector<double> edges;  ///< B + 1 bin edges /R: [min(0, z_min), z_max] unless a range is given
  std::vector<double> p;      ///< B probabilities (fraction of non-hole directions per bin)
  std::uint64_t outside_range = 0;  ///< non-hole directions outside [edges.front, edges.back]
  Iso25178 iso;
};

/// Casts options.rays directions of the chosen set and reduces them to the statistics above.
/// Throws InputError ("ProfileOptions") for rays == 0 or above kMaxProfileRays (before allocating),
/// bins < 1 or an empty or inverted range.
DepthProfile depth_profile(const RayCaster& caster, const ProfileOptions& options);

/// The same with the particle's shared caster (g.caster()).
DepthProfile depth_profile(const ParticleGeometry& g, const ProfileOptions& options);

/// One-off form building its own caster.
DepthProfile depth_profile(const Particle& p, const ProfileOptions& options);

}  // namespace qsphere
