// The endpoint correction for Hertz contact under a fixed-step integrator: the impulse that the
// sampled force K δ^(3/2) misses at a contact onset or separation. SI units (N, m, s).
// Thread-safety: pure functions.
#pragma once

#include <cmath>

namespace qsphere::dem {

/// The Hurwitz zeta function ζ(−3/2, a) = Σₙ (n + a)^(3/2), analytically continued, for a in
/// (0, 2]: the sum up to q = a + 10, then the Euler–Maclaurin tail with five Bernoulli terms
/// (the first omitted one is below 1e-14; the rounding of the cancelling partial sums, ~q^(5/2),
/// makes the absolute error ~1e-13). Square roots, not std::pow: the engine calls it at every
/// contact onset and separation.
inline double hurwitz_zeta_m32(double a) {
  double sum = 0;
  for (int n = 0; n < 10; ++n) sum += (n + a) * std::sqrt(n + a);
  const double q = a + 10, rq = std::sqrt(q), iq = 1 / q;
  // q^(5/2)/(−5/2) + q^(3/2)/2 + Σₖ B₂ₖ/(2k)! (−3/2)(−1/2)…(2k − 7/2) q^(5/2 − 2k)
  constexpr double c[] = {1.0 / 12 * -1.5, -1.0 / 720 * -1.5 * -0.5 * 0.5, 1.0 / 30240 * -1.5 * -0.5 * 0.5 * 1.5 * 2.5,
                          -1.0 / 1209600 * -1.5 * -0.5 * 0.5 * 1.5 * 2.5 * 3.5 * 4.5,
                          1.0 / 47900160 * -1.5 * -0.5 * 0.5 * 1.5 * 2.5 * 3.5 * 4.5 * 5.5 * 6.5};
  double tail = 0, p = rq;  // q^(1/2), then q^(−3/2), q^(−7/2), …
  for (int k = 0; k < 5; ++k) {
    tail += c[k] * p;
    p *= iq * iq;
  }
  return sum + q * q * rq / -2.5 + 0.5 * q * rq + tail;
}

/// The impulse (N·s, along the wall normal) by which a fixed step dt (s) over-counts the force
/// K δ^(3/2) (K in N/m^1.5) at one end of a contact, where δ grows (or, time-reversed, shrinks)
/// at `rate` (m/s) and the nearest sample inside the contact lies `frac` ∈ (0, 1] steps from the
/// end. The sampled sum h Σ f(t₀ + (n + a)h) of f = c τ^(3/2) differs from ∫f by c ζ(−3/2, a)
/// h^(5/2) plus terms of higher order (Navot 1961): velocity Verlet's whole O(dt^(5/2)) energy
/// error per contact end. Subtracting it leaves O(dt^(7/2)).
inline double hertz_endpoint_impulse(double K, double rate, double frac, double dt) {
  const double u = rate * dt;
  return K * u * std::sqrt(u) * hurwitz_zeta_m32(frac) * dt;
}

}  // namespace qsphere::dem
