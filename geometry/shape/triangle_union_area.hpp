// The area of a triangle that lies inside a union of balls, exactly (to rounding): the planar
// term of the boundary of U ∩ M for a mesh solid M, where x·n is constant on each face. Lengths in
// the caller's unit (areas in unit²). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <span>

#include "geometry/model/particle.hpp"

namespace qsphere {

/// Area of triangle (a, b, c) inside the union of `balls` (none: 0). Each ball meets the
/// triangle's plane in a disc; the region T ∩ ∪discs is bounded by disc arcs kept inside T and
/// outside the other discs (the clipping kernel of the arrangements) and by the pieces of T's
/// edges inside a disc, and its area is Green's ½∮(x dy − y dx), closed form on every piece.
/// Discs identical to the bit count once; a ball tangent to the plane adds nothing. The result is
/// within a few ε·(diameter²) per piece of the exact area. A degenerate triangle (zero area) gives 0.
double triangle_area_inside_balls(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                  std::span<const Sphere> balls);

}  // namespace qsphere
