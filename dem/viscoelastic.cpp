// Calibration of Tsuji's damping coefficient from a coefficient of restitution. Dimensionless.
// Thread-safety: pure functions.
#include "dem/viscoelastic.hpp"

#include "geometry/error.hpp"

#include <stdexcept>
#include <string>

namespace qsphere::dem {

double tsuji_restitution(double alpha) {
  // State (x, v); the contact ends when x returns to 0, located by linear interpolation in the
  // last step (the velocity there is far from 0, so that error is O(h²·x'') ≈ 1e-12).
  auto acc = [alpha](double x, double v) {
    if (x <= 0) return 0.0;
    return -x * std::sqrt(x) - alpha * std::sqrt(std::sqrt(x)) * v;
  };
  // The δ^(1/4) factor is singular at onset, which limits RK4 to order ~1.3: h = 1e-4 gives
  // e to ~2e-7 (h = 1e-5 agrees to 1e-8).
  const double h = 1e-4;
  double x = 0, v = 1;
  for (int i = 0; i < 10'000'000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && xn <= 0) {
      const double f = x / (x - xn);
      return -(v + f * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;  // never separated (not reached for α ≥ 0 of any restitution > 0)
}

double tsuji_alpha(double e) {
  require(e > 0 && e <= 1, "tsuji_alpha", "restitution", "must be in (0, 1], got " + std::to_string(e));
  if (e == 1) return 0;
  double lo = 0, hi = 1;
  while (tsuji_restitution(hi) > e) hi *= 2;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace qsphere::dem
