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

/// The shortest rotation taking the unit vector d to world −z. For d·z < 1 − 1e-12 these are
/// Eigen's `Quaternion::FromTwoVectors(d, −z)` bits (its formula, written out: Eigen's version
/// also instantiates a 2×3 SVD for the near-antiparallel case, 5 s of every compile of this
/// header). Within 1.4e-6 rad of d = +z, where c = d·(−z) no longer holds the angle (cos φ
/// rounds to 1 below φ ≈ 1e-8), the axis is (d × −z) normalised, exact for this target, and the
/// angle's gap to π is atan2(|d × −z|, −c): d goes to −z to rounding, where Eigen's SVD branch is
/// off by up to φ. At d = +z exactly: π about x.
inline Eigen::Quaterniond rotation_to_minus_z(const Eigen::Vector3d& d) {
  const Eigen::Vector3d v0 = d.normalized(), v1 = -Eigen::Vector3d::UnitZ();
  const double c = v1.dot(v0);
  Eigen::Quaterniond q;
  if (c < -1 + Eigen::NumTraits<double>::dummy_precision()) {
    const Eigen::Vector3d cross = v0.cross(v1);
    const double n = std::hypot(std::hypot(cross.x(), cross.y()), cross.z());  // no underflow
    const Eigen::Vector3d axis = n > 0 ? Eigen::Vector3d(cross / n) : Eigen::Vector3d::UnitX();
    const double gap = std::atan2(n, -c);  // π − ∠(d, −z), accurate however small
    q.w() = std::sin(gap / 2);
    q.vec() = axis * std::cos(gap / 2);
    return q;
  }
  const Eigen::Vector3d axis = v0.cross(v1);
  const double s = std::sqrt((1 + c) * 2), invs = 1 / s;
  q.vec() = axis * invs;
  q.w() = s * 0.5;
  return q;
}

/// The paper's sampling: φ ∈ [0, π], ψ ∈ [0, 2π) pick the body direction
/// d = (sin φ cos ψ, sin φ sin ψ, cos φ) that faces the wall (world −z); the rotation is the
/// shortest one taking d to −z. With φ uniform (not cos φ) the directions crowd the body's poles:
/// this is not uniform on the sphere.
inline Eigen::Quaterniond paper_angles_rotation(double phi, double psi) {
  const Eigen::Vector3d d(std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi));
  return rotation_to_minus_z(d);
}

}  // namespace qsphere::dem
