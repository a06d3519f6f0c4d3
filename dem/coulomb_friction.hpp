// Tangential contact with a wall: a Mindlin spring k_t = 8 G* √(R* δ) loaded incrementally by
// the contact point's slip, limited by Coulomb's law |F_t| ≤ μ F_n.
// SI units; ξ and F_t live in the wall plane (world x, y). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace qsphere::dem {

/// Mindlin's tangential stiffness is k_t = 8 G* √(R* δ) = this · √δ (N/m^1.5), for shear modulus
/// G* (Pa) and radius R* (m): the δ-free part, computed once per subsphere.
inline double mindlin_factor(double G_eff, double R_eff) { return 8 * G_eff * std::sqrt(R_eff); }

/// Advances the tangential force history `Ft` (N, in the wall plane) by the contact point's slip
/// `slip` (m, this step): incrementally, dF_t = −k_t d(slip), with k_t now and `kt_old` at the
/// previous step; on unloading (k_t falling) the history is scaled by k_t/kt_old, and |F_t| is
/// capped at μ F_n. In this form the spring never creates energy: its stored F_t²/(2k_t) only
/// drops when k_t changes (Thornton, Cummins & Cleary 2013; LAMMPS `mindlin/rescale/force`).
/// A plain F_t = −k_t(δ) ξ would gain energy whenever δ grows under a loaded spring.
/// `sliding` reports whether the Coulomb limit acted. Returns F_t.
inline Eigen::Vector2d coulomb_force(double kt, double kt_old, double mu, double Fn, const Eigen::Vector2d& slip,
                                     Eigen::Vector2d& Ft, bool& sliding) {
  if (kt < kt_old) Ft *= kt / kt_old;
  Ft -= kt * slip;
  const double limit = mu * std::max(Fn, 0.0), f = Ft.norm();
  sliding = f > limit;
  if (sliding) Ft *= limit / f;
  return Ft;
}

}  // namespace qsphere::dem
