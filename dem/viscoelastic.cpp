// Calibration of Tsuji's damping coefficient from a coefficient of restitution. Dimensionless.
// Thread-safety: pure functions.
#include "dem/viscoelastic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "geometry/base/error.hpp"

namespace qsphere::dem {

namespace {

// The model x'' = −x^(3/2) − α x^(1/4) x' is invariant under x → λx, t → λ^(−1/4) t, so with
// z = x^(1/4), ℓ = ln z and the speed w = |x'| the scaled speed g = w / z⁵ obeys, in ρ = ln g,
// an autonomous first-order equation (s = e^(−ρ) = z⁵/w):
//   approach (x' > 0, ℓ increasing):   dρ/dℓ = −4s² − 4αs − 5
//   rebound  (x' < 0, ℓ decreasing):   dρ/dℓ = −4s² + 4αs − 5
// and ln w = ρ + 5ℓ. The rebound's right side is < 0 for every s iff α² < 5: then ρ grows
// without bound as z → 0 and w tends to the restitution; for α ≥ √5 it has a fixed point the
// rebound runs into, w → 0 with z, and the particle creeps back forever (e = 0). Near α = √5
// the rebound passes a bottleneck at s = α/2, which takes Δℓ ≈ π/√(5(5 − α²)) and costs
// ln e ≈ −5π/√(10√5 (√5 − α)); the time spent there grows as e^(−1/5) (120 units at e = 3e-8,
// ~1e60 at 1e-300: what a solver in time cannot follow), the steps here as Δℓ.
// Only the turning point (w = 0, s → ∞) is singular in these variables, and there the motion
// is regular in time: so approach in ρ(ℓ) while g ≥ 1, the turning point in time, the rebound
// in ρ(ℓ) from g ≥ 1/4 (below the bottleneck's g = 2/α ≥ 0.89).
// Steps: |Δe| ≈ 1e-10 against half of each (2.5× fewer steps than 1e-11 would take).
constexpr double kStepL = 4e-3;     // largest step in ℓ
constexpr double kStepRho = 1e-2;   // largest change of ρ per step (rates reach ~100 at g = 1/4)
constexpr double kStepT = 1e-3;     // time step at the turning point (units δ_max/v0, undamped)
constexpr double kReboundG = 0.25;  // g at which the rebound leaves the time domain
const double kAlphaStick = std::sqrt(5.0);
// Below this 1 − e the first-order result 1 − e = (π/√5) α is used: its error, ≈ 0.99 α² (the
// next term, measured), is then under 5e-11, below the solver's (~1e-10); the solver alone would
// not resolve α for e within ~1e-10 of 1.
constexpr double kSeriesLoss = 1e-5;
// The energy the damping takes per unit α from the undamped contact (of ½), ∫ x^(1/4) x'² dt =
// 2 ∫₀^x_max x^(1/4) √(1 − 0.8 x^(5/2)) dx = 0.8 √1.25 B(½, 3/2) = π/√5; with e² = 1 − 2ΔE.
const double kLossPerAlpha = std::numbers::pi / std::sqrt(5.0);

// One classical RK4 step of dρ/dℓ = f(ρ) over `h` (negative going down in ℓ), with |h| cut so
// that ρ moves by at most kStepRho; returns the step taken.
template <class F>
double rho_step(const F& f, double& rho, double direction) {
  const double k1 = f(rho);
  const double h = direction * std::min(kStepL, kStepRho / std::abs(k1));
  const double k2 = f(rho + 0.5 * h * k1), k3 = f(rho + 0.5 * h * k2), k4 = f(rho + h * k3);
  rho += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  return h;
}

// ln e for α in (0, √5); −∞ when e is below the smallest positive double.
double log_restitution(double alpha) {
  // Approach from z₀ = 1e-3, where w = 1 − (4α/5) z⁵ − (2/5) z¹⁰ + O(z¹⁵) (the series of
  // dw/dz = −4z⁹/w − 4αz⁴, w(0) = 1) is exact in double.
  const double z0 = 1e-3, z05 = std::pow(z0, 5);
  double l = std::log(z0), rho = std::log1p(-0.8 * alpha * z05 - 0.4 * z05 * z05) - 5 * l;
  const auto approach = [alpha](double r) {
    const double s = std::exp(-r);
    return -4 * s * s - 4 * alpha * s - 5;
  };
  while (rho > 0) l += rho_step(approach, rho, +1.0);  // ρ falls at ≥ 5 per unit ℓ: ≤ 3.5e3 steps

  // The turning point in time: x'' = −x^(3/2) − α x^(1/4) x' with x bounded away from 0 (g
  // between 1/4 and 1), about 1 unit of time (≤ 1e3 steps, measured over α in (0, √5)).
  double x = std::exp(4 * l), v = std::exp(rho + 5 * l);
  const auto acc = [alpha](double xx, double vv) {
    return -xx * std::sqrt(xx) - alpha * std::sqrt(std::sqrt(xx)) * vv;
  };
  const double h = kStepT;
  for (int i = 0; !(v < 0 && -v >= kReboundG * std::pow(x, 1.25)); ++i) {
    if (i == 10'000'000) throw std::logic_error("tsuji restitution: the turning point did not end");
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }

  // The rebound down to z → 0. Once s < α, ln w = ρ + 5ℓ only falls (d(ρ + 5ℓ)/dℓ = 4s(α − s)),
  // so below the smallest double it stays there: that bounds the bottleneck's cost (≤ 3.8e4 steps).
  const double floor = std::log(std::numeric_limits<double>::denorm_min()) - 1;
  l = 0.25 * std::log(x);
  rho = std::log(-v) - 5 * l;
  const auto rebound = [alpha](double r) {
    const double s = std::exp(-r);
    return -4 * s * s + 4 * alpha * s - 5;
  };
  for (;;) {
    const double s = std::exp(-rho);
    // What is left: ρ ≈ ρ_end + 5(ℓ_end − ℓ), so ∫ 4s(α − s) dℓ = (4α/5) s + O(s²).
    if (s < 1e-17) return rho + 5 * l - 0.8 * alpha * s;
    if (s < alpha && rho + 5 * l < floor) return -std::numeric_limits<double>::infinity();
    l += rho_step(rebound, rho, -1.0);
  }
}

}  // namespace

double tsuji_restitution(double alpha) {
  require(alpha >= 0, "tsuji_restitution", "alpha", "must be >= 0, got " + std::to_string(alpha));
  if (kLossPerAlpha * alpha <= kSeriesLoss) return 1 - kLossPerAlpha * alpha;
  if (alpha >= kAlphaStick) return 0;
  return std::exp(log_restitution(alpha));
}

double tsuji_alpha(double e) {
  require(e > 0 && e <= 1, "tsuji_alpha", "restitution", "must be in (0, 1], got " + std::to_string(e));
  if (1 - e <= kSeriesLoss) return (1 - e) / kLossPerAlpha;
  // e(α) falls monotonically from 1 at α = 0 to 0 at √5; bisected on ln e, which stays
  // resolved down to the smallest double (α within 2e-5 of √5). α ≥ 7e-6 here: ≤ 60 halvings.
  const double target = std::log(e);
  double lo = 0, hi = kAlphaStick;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (log_restitution(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace qsphere::dem
