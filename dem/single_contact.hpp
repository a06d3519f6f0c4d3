// The single-contact impact predicted from the shape: the wall meets the particle at subsphere k,
// whose Hertz stiffness K_k = 4/3 E* √R_k and the body's effective mass at that contact,
// 1/m_eff = 1/m + (r×d)ᵀ I⁻¹ (r×d), give a one-degree-of-freedom Hertz impact; and a first-order
// criterion for a second subsphere reaching the wall during it. Physics only (no geometry
// back-ends). SI units (m, kg, s, N); body frame about the centre of mass; d is the unit body
// direction towards the wall. Thread-safety: pure functions and value types.
#pragma once

#include <Eigen/Core>

#include "dem/hertz.hpp"
#include "dem/impact.hpp"

namespace qsphere::dem {

/// The rigid body as a contact sees it: mass, inverse inertia for the rotation model (body frame:
/// zero for `none`, 3/trace(I) times the identity for `isotropic`, I⁻¹ for `full`), the
/// effective modulus of the materials and the approach speed.
struct ContactBody {
  double m = 0;
  Eigen::Matrix3d inv_I = Eigen::Matrix3d::Zero();
  double E_eff = 0, v0 = 0;
};
ContactBody contact_body(const ImpactOptions& o);

/// The effective mass (kg) of a normal impact through a subsphere with centre r (m, body frame
/// about the centre of mass) along d: the contact's lever arm r×d (the same for the centre and the
/// contact point, which differ along d).
double effective_mass(const ContactBody& b, const Eigen::Vector3d& r, const Eigen::Vector3d& d);

/// The elastic single-contact impact: effective mass (kg), stiffness (N/m^1.5), deepest overlap
/// δ_max = (5 m_eff v0²/4K)^(2/5) (m), peak force K δ_max^(3/2) (N), duration 2.9432 δ_max/v0 (s).
/// Exact for a body that does not turn during the contact; the turn it does make (the lever arm
/// rotates by ~ω T_c) changes F_max and T_c at second order.
struct SingleContact {
  double m_eff = 0, K = 0, delta_max = 0, f_max = 0, t_contact = 0;
};
SingleContact single_contact(const ContactBody& b, double radius, const Eigen::Vector3d& r, const Eigen::Vector3d& d);

/// How much the body's turn during k's contact lowers subsphere j relative to k's contact, per
/// unit of the impulse integral: β = m_eff ((I⁻¹(r_k×d)) × (r_j − r_k))·d (dimensionless). The gap
/// of j at time t is then g₀ − δ(t) + β (v0 t − δ(t)), to first order in the rotation.
double turn_coefficient(const ContactBody& b, const SingleContact& c, const Eigen::Vector3d& r_k, const Eigen::Vector3d& r_j,
                        const Eigen::Vector3d& d);

/// F(β) = max over the contact (τ = t/T_c ∈ [0, 1]) of (1 + β) S(τ) − 2.9432 β τ, S = δ/δ_max the
/// Hertz compression: j reaches the wall during k's contact exactly when its support gap g₀ <
/// δ_max F(β). F(0) = 1 (the deepest overlap); the maximum is in closed form at a stationary point
/// of either half of the contact (I(s) = ∫₀^s (1 − x^(5/2))^(−1/2) dx by Gauss–Legendre).
double reach_factor(double beta);

/// Whether a subsphere at support gap `gap` (m) and turn coefficient β reaches the wall during the
/// single contact `c` (the first-order criterion above). Cheap when the gap is large.
bool reaches(double gap, const SingleContact& c, double beta);

/// Whether, during the single contact `c` through subsphere `first` (body-frame centre
/// centres[first], m), another of the `n` subspheres reaches the wall: the first-order criterion
/// of `reaches` for each j, whose support gap (m) is gap(j), after one bound on the turn
/// coefficient, |β| ≤ m_eff |I⁻¹(r_k×d)|·2·reach (reach ≥ every |centre|, m), has cleared the far
/// ones with a comparison each. The one criterion of the engine's prediction and of the contact
/// statistics. `centre(j)` and `gap(j)` are callables.
template <class Centre, class Gap>
bool second_contact_predicted(const ContactBody& b, const SingleContact& c, std::uint32_t first, std::uint32_t n,
                              const Centre& centre, const Gap& gap, const Eigen::Vector3d& d, double reach) {
  const Eigen::Vector3d r_k = centre(first);
  const double beta_max = c.m_eff * (b.inv_I * r_k.cross(d)).norm() * 2 * reach;
  static const double duration = hertz_duration_factor();
  const double clear = c.delta_max * (1 + beta_max * (1 + duration));
  for (std::uint32_t j = 0; j < n; ++j) {
    if (j == first) continue;
    const double g = gap(j);
    if (g < clear && reaches(g, c, turn_coefficient(b, c, r_k, centre(j), d))) return true;
  }
  return false;
}

}  // namespace qsphere::dem
