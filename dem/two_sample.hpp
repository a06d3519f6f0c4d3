// Two-sample comparisons of impact statistics: Welch's t-test for the difference of two means
// and the Kolmogorov–Smirnov test's p-value. Units: those of the samples. Thread-safety: pure
// functions.
#pragma once

#include <cstddef>
#include <span>

namespace qsphere::dem {

/// Welch's unequal-variance t-test of mean(a) − mean(b) (Welch 1947): the difference, its
/// standard error, t, the Welch–Satterthwaite degrees of freedom, the two-sided p-value and the
/// half-width of the confidence interval at `level` (0.95: 95 %). Fewer than 2 values on a side:
/// p = NaN and an infinite half-width.
struct WelchTest {
  double difference = 0, standard_error = 0, t = 0, dof = 0, p = 0, half_width = 0;
};
WelchTest welch_test(std::span<const double> a, std::span<const double> b, double level = 0.95);

/// The probability that two samples of sizes n and m from one distribution have a KS distance of
/// at least `d`: the asymptotic Kolmogorov distribution Q(λ) = 2 Σ (−1)^(j−1) exp(−2 j² λ²) at
/// λ = (√N + 0.12 + 0.11/√N) d with N = nm/(n+m) (Stephens 1970; Press et al., Numerical
/// Recipes §14.3), good to a few % of p for N ≥ 4; the dual series below λ = 1.18. In [0, 1].
double ks_p_value(double d, std::size_t n, std::size_t m);

/// Q(λ) itself: the Kolmogorov distribution's upper tail, to 1e-12.
double kolmogorov_q(double lambda);

}  // namespace qsphere::dem
