// Which subspheres meet which: buried subspheres (inside another, or a later exact duplicate) and
// the surface-intersection graph of the rest, by the power diagram (sphere_adjacency, for the
// arrangements) or by a sweep (every pair). Particle frame and unit. Thread-safety: pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/particle.hpp"

namespace qsphere {

/// Relative distance below which two subspheres count as the same one.
inline constexpr double kNearDuplicate = 1e-8;

/// The most pairs of overlapping subspheres the exact arrangement and the deepest point take on:
/// their neighbour lists hold 8 bytes a pair (2.5e7 pairs: 200 MB), and heavily overlapping
/// particles beyond it (10⁴ subspheres all meeting all) would exhaust memory and time.
inline constexpr std::size_t kMaxOverlappingPairs = 25'000'000;

/// What the exact arrangements and the deepest point clip against, from the regular (weighted
/// Delaunay) triangulation of the balls (CGAL, exact predicates on the centres and weights r²):
/// on sphere k, the part outside every other ball is the part outside the balls whose power
/// cells neighbour k's, so only those pairs (and the triples they close) are enumerated:
/// O(N log N) for well-spread balls, however many pairs overlap.
struct SphereAdjacency {
  /// Contributes nothing to the boundary: an empty power cell (covered by the union), inside (or
  /// internally tangent to) a ball it neighbours or that contains a ball it neighbours, or an
  /// exact or near-duplicate (within kNearDuplicate) of a lower-indexed one. A ball inside
  /// another that it does not neighbour may stay unburied: the arrangement finds it covered.
  std::vector<bool> buried;
  std::vector<bool> merged;  ///< buried as a near-duplicate (a subset of buried)
  /// Per unburied subsphere, ascending: unburied subspheres whose surfaces cross its own
  /// (|R_i − R_j| < d < R_i + R_j) among its power neighbours, a buried neighbour replaced by
  /// the ball containing it; symmetric. Empty for buried ones.
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::size_t power_edges = 0;  ///< edges of the triangulation between overlapping balls
};

/// Builds the adjacency. Throws GeometryError(source, …) naming the bound when more than
/// kMaxOverlappingPairs pairs of power neighbours overlap (balls on two skew lines: O(N²) edges).
SphereAdjacency sphere_adjacency(const std::vector<Sphere>& s, const std::string& source = "particle");

/// Throws GeometryError(source, …) naming the bound when more than kMaxOverlappingPairs pairs of
/// subspheres overlap: there a ray from O meets thousands of balls, and what casts many rays (the
/// deepest point's candidates, sampled profiles, mesh checks, renders) would take hours. The
/// arrangements themselves (sphere_adjacency) do not need it. It stops counting at the bound;
/// the sweep along x still visits every pair whose x-intervals overlap.
void require_overlap_bound(const std::vector<Sphere>& s, const std::string& source);

/// Index value for "no containing ball".
inline constexpr std::uint32_t kNoContainer = 0xffffffffu;

/// buried[k]: ball k lies inside another ball (|X_j − X_k| + R_k ≤ R_j), or equals an earlier one
/// to within kNearDuplicate of its radius (centre and radius).
std::vector<bool> buried_spheres(const std::vector<Sphere>& s);

/// on_boundary[k]: some part of subsphere k's surface lies outside every other subsphere (it is
/// part of the union's boundary, outer or cavity). False for buried ones and for those whose every
/// crease is hidden inside the union. What a ray from outside can hit first. O(N log N + pairs ×
/// the neighbours scanned per crease); decided with the same conservative clipping as the
/// deepest point, then the exact kept arcs, over sphere_adjacency. Beyond kMaxOverlappingPairs
/// all are reported true.
std::vector<bool> union_boundary_spheres(const std::vector<Sphere>& s);

/// For each subsphere, the unburied subspheres whose surfaces cross its own (|R_i − R_j| < d <
/// R_i + R_j), ascending; empty for buried ones. Sweep along x: O(N log N + overlapping pairs):
/// every crossing pair, where sphere_adjacency keeps the power neighbours (tests compare them).
std::vector<std::vector<std::uint32_t>> surface_neighbours(const std::vector<Sphere>& s,
                                                           const std::vector<bool>& buried);

}  // namespace qsphere
