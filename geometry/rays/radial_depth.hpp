// Exact radial distance ρ(u) and depth z(u) = R − ρ(u) of a multi-sphere particle: the outermost
// point of the union of subspheres along the ray from O in unit direction u (particle frame,
// particle length unit). Embree finds candidates; every decision is made in double precision
// with the same kernel as the brute force, so results match it bit for bit.
// Thread-safety: a RayCaster is immutable after construction; all const methods are thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "geometry/model/direction_sampler.hpp"
#include "geometry/rays/embree_device.hpp"
#include "geometry/model/particle.hpp"

namespace qsphere {

/// Owner value for a direction that meets no subsphere (a hole).
inline constexpr std::uint32_t kNoSphere = std::numeric_limits<std::uint32_t>::max();

/// The outermost intersection along a ray from O: ρ (length unit of the particle) and the index
/// of the subsphere it lies on (the lowest index among subspheres that tie exactly).
struct RayHit {
  double rho = 0.0;
  std::uint32_t sphere = kNoSphere;
};

/// Reference implementation: max over all N subspheres of the far intersection, O(N) per ray.
/// u: unit vector. Returns nullopt for a hole.
std::optional<RayHit> radial_distance_brute_force(const Particle& p, const Eigen::Vector3d& u);

/// Owns a committed Embree scene of the particle's subspheres for repeated exact ρ queries.
class RayCaster {
 public:
  /// Builds the scene (O(N log N)) on `device`. The particle is copied; it should satisfy
  /// validate_particle.
  RayCaster(const Particle& p, const EmbreeDevice& device);
  /// One-off form with a device of its own.
  explicit RayCaster(const Particle& p);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// ρ along unit u, or nullopt for a hole. Identical to radial_distance_brute_force.
  std::optional<RayHit> cast(const Eigen::Vector3d& u) const;

  /// Batched, multi-threaded (TBB): rho[i] = ρ(dirs[i]) (NaN for a hole); owner[i] the owning
  /// subsphere (kNoSphere for a hole) when `owner` is non-empty. Spans: rho.size() ==
  /// dirs.size(), owner empty or the same size. Output does not depend on the thread count.
  void cast(std::span<const Eigen::Vector3d> dirs, std::span<double> rho,
            std::span<std::uint32_t> owner = {}) const;

  /// As above for directions first … first + rho.size() − 1 of `sampler`, generated on the fly.
  void cast(const DirectionSampler& sampler, std::uint64_t first, std::span<double> rho,
            std::span<std::uint32_t> owner = {}) const;

  const Particle& particle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-off: ρ for each unit direction (NaN for a hole), shape (M) for dirs of shape (M).
std::vector<double> radial_distance(const Particle& p, std::span<const Eigen::Vector3d> dirs);

/// One-off: z = R − ρ for each unit direction (NaN for a hole).
std::vector<double> radial_depth(const Particle& p, std::span<const Eigen::Vector3d> dirs);

}  // namespace qsphere
