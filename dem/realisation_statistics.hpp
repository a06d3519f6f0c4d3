// Statistics of realisations: R independently made particles per sample, each with an impact
// ensemble mean. The spread of one sample's realisation means (a random realisation effect plus
// the orientation noise of each mean), and across samples a one-way analysis of variance of the
// realisation means with its effect size η² and the realisations it needs to be resolved.
// Units: those of the values (N, s). Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace qsphere::dem {

/// One sample's R realisation means m_r with the standard errors se_r of each from its own
/// orientation ensemble. Model: m_r = μ + b_r + e_r, b_r ~ N(0, σ_b²) the realisation effect,
/// e_r the orientation noise (sd se_r); the sample SD s of the m_r estimates √(σ_b² + se²).
struct RealisationSpread {
  std::size_t realisations = 0;
  double mean = 0;        ///< mean of the m_r
  double between_sd = 0;  ///< sample SD of the m_r (R − 1 in the denominator); 0 for R < 2
  /// Its 95 % confidence interval under the normal model: s·√((R−1)/χ²_{0.975}) … s·√((R−1)/χ²_{0.025}),
  /// NaN for R < 2.
  double between_sd_ci_low = 0, between_sd_ci_high = 0;
  double se = 0;          ///< orientation noise of one realisation's mean: √(mean of se_r²)
  /// The realisation effect σ_b alone: √max(0, s² − se²) (moment estimate; 0 for R < 2).
  double realisation_sd = 0;
  /// P(χ²_{R−1} ≥ (R−1)s²/se²): the test of σ_b = 0 when the e_r are independent with the known
  /// se (1 for R < 2 or se = 0 with s = 0, 0 for se = 0 < s). Realisations impacted on the same
  /// orientations have positively correlated e_r, which only makes the test conservative.
  double realisation_p_value = 1;
};
/// `means` and `ses` have one entry per realisation (the same length).
RealisationSpread realisation_spread(std::span<const double> means, std::span<const double> ses);

/// One-way ANOVA of k groups (samples) of observations (realisation means).
struct OneWayAnova {
  std::size_t groups = 0, observations = 0;
  double ss_between = 0, ss_within = 0;
  double df_between = 0, df_within = 0;
  double f = 0, p_value = 1;  ///< F = MS_between/MS_within and P(F_{df_b, df_w} ≥ F)
  /// Share of the variance the grouping explains, SS_between/SS_total, and its 95 % confidence
  /// interval by inverting the noncentral F distribution in its noncentrality λ (Steiger 2004):
  /// η² = λ/(λ + n).
  double eta_squared = 0, eta_squared_ci_low = 0, eta_squared_ci_high = 0;
  double omega_squared = 0;  ///< the less biased (SS_b − df_b·MS_w)/(SS_t + MS_w), clipped at 0
};
/// Needs k ≥ 2 groups and n > k finite observations in all; groups of one observation are allowed.
OneWayAnova one_way_anova(const std::vector<std::vector<double>>& groups);

/// P(F ≤ f) for the noncentral F distribution with (d1, d2) degrees of freedom and
/// noncentrality λ ≥ 0: the Poisson(λ/2) mixture of regularised incomplete beta functions,
/// summed to a remaining weight below 1e-14.
double noncentral_f_cdf(double f, double d1, double d2, double lambda);

/// Least-squares line y = a + b·x with the standard error of b and the two-sided p-value of b = 0
/// (Student t, n − 2 degrees of freedom).
struct LinearTrend {
  double intercept = 0, slope = 0, slope_se = 0, p_value = 1;
  std::size_t n = 0;
};
LinearTrend linear_trend(std::span<const double> x, std::span<const double> y);

/// The upper-α point of the F(d1, d2) distribution: x with P(F > x) = α, 0 < α < 1, d1, d2 > 0,
/// to the last bit of GSL's tail probability (bisection on gsl_cdf_fdist_Q: GSL's own inverse
/// fails to converge, and aborts, for d2 near 10⁵ and above).
double f_critical_value(double alpha, double d1, double d2);

/// Power of the balanced one-way ANOVA with R ≥ 2 realisations per group to detect group means
/// `means` with realisation SD `sd` > 0 at level `alpha` (exact, noncentral F, λ = R·Σ(μ_g − μ̄)²/σ²).
double anova_power(std::span<const double> means, double sd, std::size_t R, double alpha = 0.05);

/// The realisations per group a balanced one-way ANOVA needs to detect group means `means` with
/// realisation SD `sd` at level `alpha` with probability `power` (exact, noncentral F, λ =
/// R·Σ(μ_g − μ̄)²/σ²); 0 when even `max_r` is not enough.
std::size_t realisations_for_power(std::span<const double> means, double sd, double alpha = 0.05,
                                   double power = 0.8, std::size_t max_r = 100000);

}  // namespace qsphere::dem
