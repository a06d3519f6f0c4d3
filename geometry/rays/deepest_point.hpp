// The deepest point of a particle's outer surface, z_max = max_u (R − ρ(u)), found from the
// geometry rather than by sampling. Particle frame and length unit. Thread-safety: pure function
// of an immutable RayCaster (uses TBB internally).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "geometry/rays/radial_depth.hpp"

namespace qsphere {

/// Where z is largest. `spheres` holds the 1–3 subspheres whose surfaces define the point (unused
/// entries kNoSphere); `candidates` how many were examined.
struct DeepestPoint {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit vector from O
  double z = 0.0;                                         ///< R − ρ(direction), particle unit
  std::array<std::uint32_t, 3> spheres{kNoSphere, kNoSphere, kNoSphere};
  std::size_t candidates = 0;
};

/// On a radial-graph surface z = R − max_k ρ_k(u) has its maxima only where ρ is locally minimal:
/// at a corner where three subsphere surfaces meet, at the point of a crease circle nearest O,
/// or at −X̂_k inside the patch of a subsphere that contains O. Each such candidate on the surface
/// is evaluated with the exact caster (so each value is a true z), and the largest is returned.
/// Holes are skipped. Only creases with a part outside every other subsphere give candidates, and
/// only their kept arcs' ends give corners (a surface corner ends a kept arc of the crease of its
/// two lowest-indexed spheres): cost ~ O(N log N + pairs ×
/// the common neighbours scanned before one is found that holds the crease whole) plus the
/// exposed creases' kept arcs.
/// Exact when the outer boundary is a radial graph (every subsphere's silhouette seen from O is
/// hidden, as for all the paper's particles); where a silhouette is exposed (an overhang) the
/// supremum of z lies at the foot of that cliff, which is not a candidate, and the result is only
/// a lower bound: callers combine it with the sampled maximum.
DeepestPoint deepest_point(const RayCaster& caster);

}  // namespace qsphere
