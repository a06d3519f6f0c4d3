// Welch's t-test and the Kolmogorov–Smirnov p-value (two_sample.hpp). Thread-safety: pure.
#include "dem/two_sample.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/ensemble.hpp"

namespace qsphere::dem {

WelchTest welch_test(std::span<const double> a, std::span<const double> b, double level) {
  WelchTest w;
  const Statistic sa = describe(a), sb = describe(b);
  w.difference = sa.mean - sb.mean;
  if (sa.n < 2 || sb.n < 2) {
    w.p = NAN;
    w.half_width = INFINITY;
    return w;
  }
  const double va = sa.sd * sa.sd / double(sa.n), vb = sb.sd * sb.sd / double(sb.n);
  w.standard_error = std::sqrt(va + vb);
  if (!(w.standard_error > 0)) {  // two constant samples: equal or certainly different
    w.t = w.difference == 0 ? 0 : std::copysign(INFINITY, w.difference);
    w.dof = double(sa.n + sb.n - 2);
    w.p = w.difference == 0 ? 1 : 0;
    return w;
  }
  w.t = w.difference / w.standard_error;
  w.dof = (va + vb) * (va + vb) / (va * va / double(sa.n - 1) + vb * vb / double(sb.n - 1));
  w.p = std::min(1.0, 2 * gsl_cdf_tdist_Q(std::abs(w.t), w.dof));
  w.half_width = gsl_cdf_tdist_Pinv(0.5 + level / 2, w.dof) * w.standard_error;
  return w;
}

double kolmogorov_q(double lambda) {
  if (!(lambda > 0)) return 1;
  if (lambda < 1.18) {
    // 1 − Q = √(2π)/λ Σ exp(−(2j−1)² π² / (8λ²)): converges fast for small λ.
    const double f = -std::numbers::pi * std::numbers::pi / (8 * lambda * lambda);
    double s = 0;
    for (int j = 1; j <= 20; ++j) s += std::exp(f * double((2 * j - 1) * (2 * j - 1)));
    return std::clamp(1 - std::sqrt(2 * std::numbers::pi) / lambda * s, 0.0, 1.0);
  }
  double s = 0;
  for (int j = 1; j <= 100; ++j) {
    const double t = std::exp(-2 * double(j) * double(j) * lambda * lambda);
    s += (j % 2 ? t : -t);
    if (t < 1e-17) break;
  }
  return std::clamp(2 * s, 0.0, 1.0);
}

double ks_p_value(double d, std::size_t n, std::size_t m) {
  if (n == 0 || m == 0) return NAN;
  const double N = double(n) * double(m) / double(n + m), r = std::sqrt(N);
  return kolmogorov_q((r + 0.12 + 0.11 / r) * d);
}

}  // namespace qsphere::dem
