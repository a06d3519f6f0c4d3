// Which subspheres meet which: buried subspheres (inside another, or a later exact duplicate) and
// the surface-intersection graph of the rest. Particle frame and unit. Thread-safety: pure.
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

/// Throws GeometryError(source, …) naming the bound when more than kMaxOverlappingPairs pairs of
/// subspheres overlap. It stops counting at the bound; the sweep along x still visits every pair
/// whose x-intervals overlap (O(N²) for balls spread in one plane x = const).
void require_overlap_bound(const std::vector<Sphere>& s, const std::string& source);

/// buried[k]: ball k lies inside another ball (|X_j − X_k| + R_k ≤ R_j), or equals an earlier one
/// to within kNearDuplicate of its radius (centre and radius).
std::vector<bool> buried_spheres(const std::vector<Sphere>& s);

/// on_boundary[k]: some part of subsphere k's surface lies outside every other subsphere (it is
/// part of the union's boundary, outer or cavity). False for buried ones and for those whose every
/// crease is hidden inside the union. What a ray from outside can hit first. O(N log N + pairs ×
/// the neighbours scanned per crease); decided with the same conservative clipping as the
/// deepest point, then the exact kept arcs. Beyond kMaxOverlappingPairs all are reported true.
std::vector<bool> union_boundary_spheres(const std::vector<Sphere>& s);

/// For each subsphere, the unburied subspheres whose surfaces cross its own (|R_i − R_j| < d <
/// R_i + R_j), ascending; empty for buried ones. Sweep along x: O(N log N + overlapping pairs).
std::vector<std::vector<std::uint32_t>> surface_neighbours(const std::vector<Sphere>& s,
                                                           const std::vector<bool>& buried);

}  // namespace qsphere
