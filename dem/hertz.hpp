// Hertz normal contact: stiffness, force and elastic energy, and the analytic head-on impact.
// SI units (N, m, kg, s). Thread-safety: pure functions.
#pragma once

#include <cmath>

namespace qsphere::dem {

/// K = 4/3 E* √R* (N/m^1.5) from the effective modulus E* (Pa) and radius R* (m).
inline double hertz_stiffness(double E_eff, double R_eff) { return 4.0 / 3.0 * E_eff * std::sqrt(R_eff); }

/// F = K δ^(3/2) (N) for overlap δ (m); 0 for δ ≤ 0.
inline double hertz_force(double K, double delta) { return delta > 0 ? K * delta * std::sqrt(delta) : 0.0; }

/// Elastic energy 2/5 K δ^(5/2) (J) stored at overlap δ.
inline double hertz_energy(double K, double delta) {
  return delta > 0 ? 0.4 * K * delta * delta * std::sqrt(delta) : 0.0;
}

/// 2 ∫₀¹ dx / √(1 − x^(5/2)) = (4/5) Γ(2/5) Γ(1/2) / Γ(9/10) ≈ 2.94328: T_c = this · δ_max / v₀.
inline double hertz_duration_factor() {
  return 0.8 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
}

/// The analytic elastic head-on impact of effective mass m (kg) at speed v0 (m/s) on stiffness K.
struct HertzImpact {
  double delta_max;  ///< (5 m v0² / (4K))^(2/5), m
  double f_max;      ///< K δ_max^(3/2), N
  double t_contact;  ///< 2.9432 δ_max / v0, s
};

/// The standard result (Johnson 1985, §11.4), from energy: ½ m v0² = 2/5 K δ_max^(5/2). The
/// paper's printed Eqs. 7–8 do not reduce to it (Eq. 8's factor 188 has no such form); this is
/// what the tests and the README use.
inline HertzImpact hertz_impact(double K, double m, double v0) {
  const double d = std::pow(5 * m * v0 * v0 / (4 * K), 0.4);
  return {d, K * d * std::sqrt(d), hertz_duration_factor() * d / v0};
}

}  // namespace qsphere::dem
