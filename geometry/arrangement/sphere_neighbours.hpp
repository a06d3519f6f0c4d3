// Which subspheres meet which: buried subspheres (inside another, or a later exact duplicate) and
// the surface-intersection graph of the rest, by the power diagram (sphere_adjacency, for the
// arrangements) or by a sweep (every pair). Particle frame and unit. Thread-safety: pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/arrangement/sphere_adjacency.hpp"
#include "geometry/model/particle.hpp"

namespace qsphere {

/// Throws GeometryError(source, …) naming the bound when more than kMaxOverlappingPairs pairs of
/// subspheres overlap: there a ray from O meets thousands of balls, and what casts many rays (the
/// deepest point's candidates, sampled profiles, mesh checks, renders) would take hours. The
/// arrangements themselves (sphere_adjacency) do not need it. It stops counting at the bound;
/// the sweep along x still visits every pair whose x-intervals overlap.
void require_overlap_bound(const std::vector<Sphere>& s, const std::string& source);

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
