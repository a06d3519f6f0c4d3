// The support function of a multi-sphere particle, where a wall meets it: for a unit body
// direction d (from O towards the wall), h(d) = max_k (X_k·d + R_k), reached on the owner
// subsphere k at the contact point c = X_k + R_k d. The owner regions {d : k owns h} tile the
// sphere of directions; each is a spherical polygon bounded by small-circle arcs
// (X_k − X_j)·d = R_j − R_k, built exactly as a sphere-patch arrangement (carrier: the unit
// sphere of directions, frame pole +z) and integrated by the patch integrator under the
// solid-angle measure or the paper's angles (dφ dψ / 2π², φ from +z). Lengths in units of R
// (the normalised particle); depths R − h(d) /R. Thread-safety: pure functions and immutable
// values (TBB inside, results independent of the thread count).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "geometry/model/direction_sampler.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/arrangement/patch_arrangement.hpp"

namespace qsphere {

/// The support in one direction: h (/R), the owner and the runner-up (the lowest index wins a
/// tie), their gap h₁ − h₂ ≥ 0 (+∞ for one subsphere) and the contact point on the owner.
struct SupportPoint {
  double h = 0;
  std::uint32_t owner = kNoPatch, runner_up = kNoPatch;
  double gap = 0;
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();
};

/// Brute force over the N subspheres of `p` (its own unit); d must be a unit vector.
SupportPoint support_point(const Particle& p, const Eigen::Vector3d& d);

/// Batched (TBB): owner[i] and h[i] (the particle's unit) for directions first … first + n − 1 of
/// `sampler`. Spans of equal size n. Deterministic.
void support_owners(const Particle& p, const DirectionSampler& sampler, std::uint64_t first, std::span<std::uint32_t> owner,
                    std::span<double> h);

/// The owner regions as a sphere-patch arrangement: patch k is subsphere k's region (Buried when
/// its ball lies inside another's, or it is a later near-duplicate: it never owns), bounded by
/// arcs of the circles where two subspheres tie; each region lists its own copy of each of its
/// arcs (left = k, on the side of the axis X_k − X_j; right = j, which holds its own copy), and
/// the vertices are one per tie triple (where four or more tie at one point, it is listed once
/// per triple). `neighbours[k]`: the subspheres whose ties bound region k, found and then
/// certified exactly (every other subsphere loses to k on a cap that contains the region).
struct SupportRegions : PatchArrangement {
  Particle particle;  ///< normalised (R = 1)
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::size_t dominated = 0;  ///< subspheres whose ball lies inside another's
};

/// Builds the regions of the normalised `p`. Cost ~ O(N² + Σ_k |neighbours_k|³).
SupportRegions support_regions(const Particle& p);

/// Whether unit direction d lies in region k: k's support is at least every neighbour's.
bool owns(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& d);

/// The least and largest a·d over region k (a unit): on its arcs, or at ±a inside it.
std::pair<double, double> axis_range(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& a);

}  // namespace qsphere
