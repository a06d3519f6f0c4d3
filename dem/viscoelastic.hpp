// Viscoelastic normal damping in Tsuji's form, F_d = −α √(m* K) δ^(1/4) δ̇ (Tsuji, Tanaka &
// Ishida 1992), with α set from a target coefficient of restitution. SI units.
// Thread-safety: pure functions.
#pragma once

#include <cmath>

namespace qsphere::dem {

/// Damping force (N, along the contact normal, positive pushes apart) for overlap δ (m), overlap
/// rate δ̇ (m/s, positive approaching) and coefficient η = α √(m* K); 0 for δ ≤ 0. With it
/// m* δ̈ = −K δ^(3/2) − η δ^(1/4) δ̇.
inline double tsuji_damping_force(double eta, double delta, double delta_rate) {
  return delta > 0 ? eta * std::sqrt(std::sqrt(delta)) * delta_rate : 0.0;
}

/// The α for which a head-on Hertz impact with this damping rebounds with restitution e ∈ (0, 1].
/// Tsuji's α makes e independent of the impact speed: in units of δ_max and δ_max/v0 the motion is
/// x'' = −x^(3/2) − α x^(1/4) x', x(0) = 0, x'(0) = 1, whatever m, K and v0. Solved here by
/// bisection on that ODE (classical RK4, step 1e-4 in those units, ~3e4 steps per contact), to
/// |Δe| ≈ 2e-7 — below the integrator error of any practical DEM step. Throws InputError outside (0, 1].
double tsuji_alpha(double restitution);

/// The restitution of the dimensionless model above for a given α ≥ 0 (RK4, as tsuji_alpha).
double tsuji_restitution(double alpha);

}  // namespace qsphere::dem
