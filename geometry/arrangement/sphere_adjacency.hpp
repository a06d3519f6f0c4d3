// Which balls the arrangements must clip against: the regular (weighted Delaunay) triangulation of
// the balls (CGAL inside the .cpp), its buried balls and overlapping power neighbours. Particle
// frame and unit. Thread-safety: pure function.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/base/error.hpp"
#include "geometry/model/particle.hpp"

namespace qsphere {

/// Relative distance below which two subspheres count as the same one.
inline constexpr double kNearDuplicate = 1e-8;

/// The most pairs of overlapping subspheres the exact arrangement and the deepest point take on:
/// their neighbour lists hold 8 bytes a pair (2.5e7 pairs: 200 MB), and heavily overlapping
/// particles beyond it (10⁴ subspheres all meeting all) would exhaust memory and time.
inline constexpr std::size_t kMaxOverlappingPairs = 25'000'000;

/// How two balls a, b at centre distance d = |X_a − X_b| meet: the one set of tests the power
/// diagram (sphere_adjacency) and the sweep (buried_spheres, surface_neighbours) both use.
/// The same ball: centres and radii within kNearDuplicate of the larger radius (their crease
/// circle is ill-conditioned and moves the surface by less than 1e-8 R); the later one merges.
inline bool near_duplicate_balls(const Sphere& a, const Sphere& b, double d) {
  const double tol = kNearDuplicate * std::max(a.radius, b.radius);
  return d <= tol && std::abs(a.radius - b.radius) <= tol;
}
/// `inner` inside (or internally tangent to) `outer`: either form of the test, so that every pair
/// surfaces_cross leaves out with d ≤ |R_a − R_b| has its smaller ball inside, whichever way d
/// rounds (one left out of both would count as a whole sphere).
inline bool ball_inside(const Sphere& inner, const Sphere& outer, double d) {
  return d + inner.radius <= outer.radius || d <= outer.radius - inner.radius;
}
/// The two surfaces cross in a circle: |R_a − R_b| < d < R_a + R_b.
inline bool surfaces_cross(const Sphere& a, const Sphere& b, double d) {
  return d < a.radius + b.radius && d > std::abs(a.radius - b.radius);
}

/// The refusal of a particle beyond kMaxOverlappingPairs, one message for both counts: `pairs`
/// says which pairs were counted ("overlap", "overlap as power neighbours"), `beyond` what needs
/// them, `still` what works without it.
inline GeometryError pair_bound_error(const std::string& source, std::size_t n, const std::string& pairs,
                                      const std::string& beyond, const std::string& still) {
  return GeometryError(source, "more than " + std::to_string(kMaxOverlappingPairs) + " pairs of its " +
                                   std::to_string(n) + " subspheres " + pairs + ": beyond the bound of " + beyond +
                                   "; " + still);
}

/// What the exact arrangements and the deepest point clip against, from the regular (weighted
/// Delaunay) triangulation of the balls (CGAL, exact predicates on the centres and weights r²):
/// on sphere k, the part outside every other ball is the part outside the balls whose power
/// cells neighbour k's, so only those pairs (and the triples they close) are enumerated:
/// O(N log N) for well-spread balls, however many pairs overlap.
struct SphereAdjacency {
  /// Contributes nothing to the boundary: an empty power cell (covered by the union), inside (or
  /// internally tangent to) a ball it neighbours (in the diagram of the balls left after the
  /// buried ones are taken out: rebuilt until none is buried), or an exact or near-duplicate
  /// (within kNearDuplicate) of a lower-indexed one. A ball inside another that it does not
  /// neighbour may stay unburied: the arrangement finds it covered.
  std::vector<bool> buried;
  std::vector<bool> merged;  ///< buried as a near-duplicate (a subset of buried)
  /// Per unburied subsphere, ascending: unburied subspheres whose surfaces cross its own
  /// (|R_i − R_j| < d < R_i + R_j) among its power neighbours in the diagram of the unburied
  /// balls; symmetric. Empty for buried ones.
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::size_t power_edges = 0;  ///< edges of the triangulation between overlapping balls
};

/// Builds the adjacency. Throws GeometryError(source, …) naming the bound when more than
/// kMaxOverlappingPairs pairs of power neighbours overlap (balls on two skew lines: O(N²) edges).
SphereAdjacency sphere_adjacency(const std::vector<Sphere>& s, const std::string& source = "particle");

}  // namespace qsphere
