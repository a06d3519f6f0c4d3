// Measures of one flat triangle: the distance from a point, the solid angle it subtends. Lengths
// in the caller's unit, angles in steradians. Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>

namespace qsphere {

/// Distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection §5.1.5).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

/// Solid angle of the triangle (a, b, c) seen from the origin, positive when a·(b × c) > 0: the
/// vertices turn counter-clockwise seen from beyond the triangle (from outside a closed outward
/// mesh around the origin), clockwise seen from the origin (Van Oosterom & Strackee 1983).
double triangle_solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace qsphere
