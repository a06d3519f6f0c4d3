// Random orientations of a particle for impact ensembles. Quaternions map body to world; the
// wall is z = 0 with normal +z. Thread-safety: pure functions.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace qsphere::dem {

/// A Haar-uniform rotation (uniform on SO(3)) from three uniforms in [0, 1) (Shoemake 1992).
inline Eigen::Quaterniond uniform_rotation(double u1, double u2, double u3) {
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1), t1 = 2 * std::numbers::pi * u2,
               t2 = 2 * std::numbers::pi * u3;
  return Eigen::Quaterniond(b * std::cos(t2), a * std::sin(t1), a * std::cos(t1), b * std::sin(t2));
}

/// The paper's sampling: φ ∈ [0, π], ψ ∈ [0, 2π) pick the body direction
/// d = (sin φ cos ψ, sin φ sin ψ, cos φ) that faces the wall (world −z); the rotation is the
/// shortest one taking d to −z. With φ uniform (not cos φ) the directions crowd the body's poles:
/// this is not uniform on the sphere.
inline Eigen::Quaterniond paper_angles_rotation(double phi, double psi) {
  const Eigen::Vector3d d(std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi));
  return Eigen::Quaterniond::FromTwoVectors(d, -Eigen::Vector3d::UnitZ());
}

}  // namespace qsphere::dem
