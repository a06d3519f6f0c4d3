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
/// x'' = −x^(3/2) − α x^(1/4) x', x(0) = 0, x'(0) = 1, whatever m, K and v0. The result lies in
/// [0, √5): from α = √5 on the particle never leaves the wall (see tsuji_restitution). Bisection
/// on ln e to 1e-12 relative in α, so every positive double e has its α, in bounded time (≤ 0.14 s
/// here, for the smallest); (1 − e)·√5/π within 1e-5 of 1. Throws InputError outside (0, 1].
double tsuji_alpha(double restitution);

/// The restitution of the dimensionless model above for α ≥ 0: 1 at α = 0, falling to 0 as
/// α → √5 (ln e ≈ −5π/√(10√5 (√5 − α))), exactly 0 from α = √5 on, where the damping holds the
/// particle back for ever; π/√5·α ≈ 1 − e for small α. Solved in the model's scale-invariant
/// variables (viscoelastic.cpp), so the cost does not grow as e → 0 (≤ 4.3e4 steps); |Δe| ≤ 1e-10
/// (against itself at half the steps; within 1e-8 of RK4 in time at 5e-6). 0 where e is below
/// the smallest positive double; 1 − (π/√5)α where that is within 1e-5 of 1.
double tsuji_restitution(double alpha);

}  // namespace qsphere::dem
