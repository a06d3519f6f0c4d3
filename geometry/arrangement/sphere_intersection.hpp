// Where subsphere surfaces meet: the circle of two (a crease) and the points of three (corners).
// Particle frame and unit. Thread-safety: pure functions and value types.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "geometry/model/particle.hpp"

namespace qsphere {

/// A circle in space: q(t) = centre + radius (cos t e1 + sin t e2), with (e1, e2, axis) a
/// right-handed orthonormal frame, so +t runs counter-clockwise seen from the tip of `axis`.
struct Circle3 {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(), e1 = Eigen::Vector3d::UnitX(),
                  e2 = Eigen::Vector3d::UnitY();
  double radius = 0.0;
  Eigen::Vector3d at(double t) const;
  Eigen::Vector3d tangent(double t) const;  ///< dq/dt
};

/// The circle with this centre, axis (normalised here) and radius, with a fixed choice of e1.
Circle3 make_circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double radius);

/// The circle where the surfaces of a and b meet, axis pointing from b towards a; nullopt when
/// they do not cross (apart, nested or tangent).
std::optional<Circle3> crease_circle(const Sphere& a, const Sphere& b);

/// The silhouette of sphere s seen from O: the circle where rays from O touch it, axis X̂ (so +t
/// runs counter-clockwise seen from outside, the visible cap on the left); nullopt when s
/// contains O (it has no silhouette).
std::optional<Circle3> silhouette_circle(const Sphere& s);

/// The points common to three sphere surfaces (trilateration): returns how many were written to
/// out (0 or 2; a tangent triple gives two equal points). Collinear centres give 0.
int triple_points(const Sphere& s1, const Sphere& s2, const Sphere& s3, Eigen::Vector3d out[2]);

/// The two points of sphere s on both planes n1·x = c1 and n2·x = c2 (unit normals n1, n2): returns
/// 2 (equal points where the line only touches s, the nearest point of the line where it misses
/// it), or 0 when the planes are parallel.
int sphere_two_planes(const Sphere& s, const Eigen::Vector3d& n1, double c1, const Eigen::Vector3d& n2, double c2,
                      Eigen::Vector3d out[2]);

}  // namespace qsphere
