// The realisation estimators on synthetic data with known variance components, each against an
// independent computation (GSL's statistics, fits and distributions, or Monte Carlo).
#include <gtest/gtest.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include <cmath>
#include <memory>
#include <vector>

#include "dem/realisation_statistics.hpp"
#include "geometry/base/error.hpp"

using namespace qsphere;
using namespace qsphere::dem;

namespace {
using Rng = std::unique_ptr<gsl_rng, void (*)(gsl_rng*)>;
Rng rng(unsigned long seed) {
  Rng r(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  gsl_rng_set(r.get(), seed);
  return r;
}
// Three binomial standard deviations of a fraction p estimated from n trials: the tolerance of
// every coverage and level check below (fails by chance with probability ~0.3 %, but the seeds
// are fixed, so a pass is reproducible and a broken estimator is off by far more).
double three_sigma(double p, double n) { return 3 * std::sqrt(p * (1 - p) / n); }
}  // namespace

TEST(RealisationSpread, MatchesGslAndItsIntervalCoversTheTrueSpread) {
  // m_r = μ + b_r + e_r, σ_b = 0.5, orientation noise 0.1: the means' SD is √(0.25 + 0.01).
  const double sigma_b = 0.5, se = 0.1, truth = std::sqrt(sigma_b * sigma_b + se * se);
  const Rng r = rng(11);
  const int datasets = 4000, R = 8;
  int covered = 0;
  for (int d = 0; d < datasets; ++d) {
    std::vector<double> m(R), s(R, se);
    for (auto& v : m) v = 30 + gsl_ran_gaussian(r.get(), sigma_b) + gsl_ran_gaussian(r.get(), se);
    const RealisationSpread x = realisation_spread(m, s);
    if (d == 0) {
      EXPECT_NEAR(x.mean, gsl_stats_mean(m.data(), 1, R), 1e-13);
      EXPECT_NEAR(x.between_sd, gsl_stats_sd(m.data(), 1, R), 1e-13);
      EXPECT_DOUBLE_EQ(x.se, se);
      EXPECT_LT(x.between_sd_ci_low, x.between_sd);
      EXPECT_GT(x.between_sd_ci_high, x.between_sd);
    }
    covered += x.between_sd_ci_low <= truth && truth <= x.between_sd_ci_high;
  }
  EXPECT_NEAR(double(covered) / datasets, 0.95, three_sigma(0.95, datasets));
  // One realisation has no spread to measure.
  const RealisationSpread one = realisation_spread(std::vector<double>{1.0}, std::vector<double>{0.1});
  EXPECT_EQ(one.between_sd, 0.0);
  EXPECT_TRUE(std::isnan(one.between_sd_ci_low));
  EXPECT_THROW(realisation_spread(std::vector<double>{1.0, 2.0}, std::vector<double>{0.1}), InputError);
}

TEST(RealisationSpread, SeparatesTheRealisationEffectFromTheOrientationNoise) {
  // Without a realisation effect the test of σ_b = 0 rejects at its level; with σ_b = 0.3 and
  // orientation noise 0.1, s² − se² estimates σ_b² without bias (its mean over datasets, within
  // 4 standard errors of that mean), and the test rejects far more often.
  const Rng r = rng(12);
  const int datasets = 4000, R = 8;
  const double se = 0.1;
  int rejected = 0;
  for (int d = 0; d < datasets; ++d) {
    std::vector<double> m(R), s(R, se);
    for (auto& v : m) v = 25 + gsl_ran_gaussian(r.get(), se);
    rejected += realisation_spread(m, s).realisation_p_value < 0.05;
  }
  EXPECT_NEAR(double(rejected) / datasets, 0.05, three_sigma(0.05, datasets));
  const double sigma_b = 0.3;
  std::vector<double> excess;
  int detected = 0;
  for (int d = 0; d < datasets; ++d) {
    std::vector<double> m(R), s(R, se);
    for (auto& v : m) v = 25 + gsl_ran_gaussian(r.get(), sigma_b) + gsl_ran_gaussian(r.get(), se);
    const RealisationSpread x = realisation_spread(m, s);
    excess.push_back(x.between_sd * x.between_sd - se * se);
    if (x.between_sd > se) {
      // s² − se² cancels: agreement to rounding of s² (~1e-16 relative), not of the difference.
      EXPECT_NEAR(x.realisation_sd * x.realisation_sd, excess.back(), 1e-14 * x.between_sd * x.between_sd);
    } else {
      EXPECT_EQ(x.realisation_sd, 0.0);
    }
    detected += x.realisation_p_value < 0.05;
  }
  const double mean_excess = gsl_stats_mean(excess.data(), 1, excess.size());
  EXPECT_NEAR(mean_excess, sigma_b * sigma_b, 4 * gsl_stats_sd(excess.data(), 1, excess.size()) / std::sqrt(double(datasets)));
  // Its power: s² = (σ_b² + se²)·χ²_7/7, so it rejects when 10·χ²_7 exceeds χ²_7's 95 % point.
  const double power = gsl_cdf_chisq_Q(gsl_cdf_chisq_Qinv(0.05, R - 1) * se * se / (sigma_b * sigma_b + se * se), R - 1);
  EXPECT_NEAR(double(detected) / datasets, power, three_sigma(power, datasets));
}

TEST(NoncentralF, ReducesToTheCentralFAndAgreesWithMonteCarlo) {
  for (double f : {0.3, 1.0, 2.5})
    EXPECT_NEAR(noncentral_f_cdf(f, 3, 20, 0.0), gsl_cdf_fdist_P(f, 3, 20), 1e-14);
  // F' = (χ'²_{d1}(λ)/d1)/(χ²_{d2}/d2), χ'² drawn as (Z + √λ)² + Σ Z².
  const double d1 = 3, d2 = 20, lambda = 6;
  const Rng r = rng(5);
  const int n = 200000;
  std::vector<double> draws(n);
  for (auto& v : draws) {
    double num = std::pow(gsl_ran_gaussian(r.get(), 1) + std::sqrt(lambda), 2);
    for (int i = 1; i < d1; ++i) num += std::pow(gsl_ran_gaussian(r.get(), 1), 2);
    v = (num / d1) / (gsl_ran_chisq(r.get(), d2) / d2);
  }
  for (double f : {0.8, 2.0, 4.0}) {
    double below = 0;
    for (double v : draws) below += v <= f;
    const double p = noncentral_f_cdf(f, d1, d2, lambda);
    EXPECT_NEAR(below / n, p, three_sigma(p, n) + 1e-4) << "f = " << f;
  }
  // A large noncentrality sums many Poisson terms and still reaches 1 far out.
  EXPECT_NEAR(noncentral_f_cdf(1e6, 4, 30, 2000), 1.0, 1e-12);
}

TEST(OneWayAnova, AgreesWithADummyRegressionAndHoldsItsLevelAndCoverage) {
  // Four groups (samples) of 8 realisation means.
  const std::vector<double> mu = {30.0, 30.6, 31.0, 32.0};
  const double sigma = 0.8;
  const std::size_t k = 4, R = 8;
  const Rng r = rng(3);
  auto draw = [&](bool effect) {
    std::vector<std::vector<double>> g(k, std::vector<double>(R));
    for (std::size_t i = 0; i < k; ++i)
      for (auto& v : g[i]) v = (effect ? mu[i] : 30.0) + gsl_ran_gaussian(r.get(), sigma);
    return g;
  };
  // Independent: the residual sum of squares of y on group indicators (gsl_multifit_linear).
  {
    const auto g = draw(true);
    const OneWayAnova a = one_way_anova(g);
    const std::size_t n = k * R;
    gsl_matrix* X = gsl_matrix_calloc(n, k);
    gsl_vector* y = gsl_vector_alloc(n);
    gsl_vector* c = gsl_vector_alloc(k);
    gsl_matrix* cov = gsl_matrix_alloc(k, k);
    for (std::size_t i = 0; i < k; ++i)
      for (std::size_t j = 0; j < R; ++j) {
        gsl_matrix_set(X, i * R + j, i, 1.0);
        gsl_vector_set(y, i * R + j, g[i][j]);
      }
    double sse = 0;
    gsl_multifit_linear_workspace* w = gsl_multifit_linear_alloc(n, k);
    gsl_multifit_linear(X, y, c, cov, &sse, w);
    double ybar = 0, sst = 0;
    for (std::size_t i = 0; i < n; ++i) ybar += gsl_vector_get(y, i) / double(n);
    for (std::size_t i = 0; i < n; ++i) sst += std::pow(gsl_vector_get(y, i) - ybar, 2);
    EXPECT_NEAR(a.ss_within, sse, 1e-10 * sst);
    EXPECT_NEAR(a.ss_between, sst - sse, 1e-10 * sst);
    const double f = ((sst - sse) / 3) / (sse / double(n - k));
    EXPECT_NEAR(a.f, f, 1e-9 * f);
    EXPECT_NEAR(a.p_value, gsl_cdf_fdist_Q(f, 3, double(n - k)), 1e-12);
    EXPECT_NEAR(a.eta_squared, (sst - sse) / sst, 1e-12);
    gsl_multifit_linear_free(w);
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(y);
    gsl_vector_free(c);
  }
  // Without an effect p < 0.05 in 5 % of datasets; with one, the η² interval covers the truth
  // λ/(λ + n), λ = R·Σ(μ_g − μ̄)²/σ², in 95 %.
  const int datasets = 600;
  int rejected = 0, covered = 0;
  double mbar = 0;
  for (double m : mu) mbar += m / double(k);
  double lambda = 0;
  for (double m : mu) lambda += double(R) * (m - mbar) * (m - mbar) / (sigma * sigma);
  const double eta_true = lambda / (lambda + double(k * R));
  for (int d = 0; d < datasets; ++d) {
    rejected += one_way_anova(draw(false)).p_value < 0.05;
    const OneWayAnova a = one_way_anova(draw(true));
    covered += a.eta_squared_ci_low <= eta_true && eta_true <= a.eta_squared_ci_high;
  }
  EXPECT_NEAR(double(rejected) / datasets, 0.05, three_sigma(0.05, datasets));
  EXPECT_NEAR(double(covered) / datasets, 0.95, three_sigma(0.95, datasets));
  EXPECT_THROW(one_way_anova({{1.0}, {2.0}}), InputError);
}

TEST(LinearTrend, AgreesWithGslFitLinear) {
  const std::vector<double> x = {40, 40, 80, 80, 100, 100, 160, 160, 300};
  const std::vector<double> y = {31.2, 30.8, 30.1, 30.5, 30.0, 29.7, 29.9, 29.4, 29.0};
  const LinearTrend t = linear_trend(x, y);
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  EXPECT_NEAR(t.intercept, c0, 1e-12);
  EXPECT_NEAR(t.slope, c1, 1e-14);
  // gsl_fit_linear's cov11 is σ²/Sxx with σ² = sumsq/(n − 2).
  EXPECT_NEAR(t.slope_se, std::sqrt(cov11), 1e-15);
  EXPECT_NEAR(t.p_value, 2 * gsl_cdf_tdist_Q(std::abs(c1) / std::sqrt(cov11), double(x.size() - 2)), 1e-12);
}

TEST(RealisationsForPower, MatchesCohensTableForAMediumEffect) {
  // Cohen (1988), Table 8.4.4: k = 4 groups, f = 0.25, α = 0.05, power 0.80 → n = 45 per group.
  // Means with Σ(μ − μ̄)²/k = f²σ² for σ = 1: ±√(4·0.0625/4) = ±0.25 in pairs.
  const std::vector<double> m = {-0.25, -0.25, 0.25, 0.25};
  EXPECT_EQ(realisations_for_power(m, 1.0), 45u);
  // The power itself straddles 0.80 there (the table rounds n up), and rises with R.
  EXPECT_GE(anova_power(m, 1.0, 45), 0.80);
  EXPECT_LT(anova_power(m, 1.0, 44), 0.80);
  EXPECT_LT(anova_power(m, 1.0, 10), anova_power(m, 1.0, 20));
  // A larger effect needs fewer; equal means are never resolved (0: no R reaches the power).
  EXPECT_LT(realisations_for_power(m, 0.5), 45u);
  EXPECT_EQ(realisations_for_power(std::vector<double>{1.0, 1.0, 1.0}, 1.0), 0u);
}

TEST(RealisationStatistics, NonFiniteInputsAreRefused) {
  const double nan = std::nan(""), inf = INFINITY;
  EXPECT_THROW(realisation_spread(std::vector<double>{1.0, nan}, std::vector<double>{0.1, 0.1}), InputError);
  EXPECT_THROW(realisation_spread(std::vector<double>{1.0, 2.0}, std::vector<double>{0.1, -0.1}), InputError);
  EXPECT_THROW(one_way_anova({{1.0, 2.0}, {3.0, inf}}), InputError);
  EXPECT_THROW(noncentral_f_cdf(1.0, 3, 28, nan), InputError);
  EXPECT_THROW(noncentral_f_cdf(nan, 3, 28, 1.0), InputError);
  EXPECT_THROW(noncentral_f_cdf(1.0, 0, 28, 1.0), InputError);
  EXPECT_THROW(anova_power(std::vector<double>{1.0, 2.0}, 1.0, 1), InputError);
  // A huge but finite noncentrality is answered (≈ 0 below the critical value), in bounded work.
  EXPECT_LT(noncentral_f_cdf(3.0, 3, 28, 1e40), 1e-15);
}

TEST(FCriticalValue, AgreesWithGslWhereItConvergesAndWithTheChiSquareLimitBeyond) {
  for (double d1 : {1.0, 3.0, 4.0, 10.0})
    for (double d2 : {5.0, 100.0, 1000.0}) {
      const double x = qsphere::dem::f_critical_value(0.05, d1, d2);
      // GSL refines its own inverse to about 1e-10 relative; ours is bisected to the last bit.
      EXPECT_NEAR(x, gsl_cdf_fdist_Qinv(0.05, d1, d2), 1e-9 * x) << d1 << " " << d2;
      EXPECT_NEAR(gsl_cdf_fdist_Q(x, d1, d2), 0.05, 1e-14);
    }
  // Beyond GSL's reach (its inverse aborts from d2 ≈ 10⁵): d1·F → χ²(d1) as d2 → ∞, the upper
  // point moving by about 9/d2 for d1 = 4 (measured between d2 = 10⁴ and the limit).
  const double limit = gsl_cdf_chisq_Qinv(0.05, 4) / 4;
  for (double d2 : {1e5, 4e5, 1e7, 1e9}) {
    const double x = qsphere::dem::f_critical_value(0.05, 4, d2);
    EXPECT_GT(x, limit);
    EXPECT_NEAR(x, limit, 20 / d2) << d2;
    // The tail at the bisected point: one ulp of x moves Q by about its density × ulp ≈ 1e-16;
    // 1e-13 leaves room for GSL's own rounding of Q at large d2.
    EXPECT_NEAR(gsl_cdf_fdist_Q(x, 4, d2), 0.05, 1e-13);
  }
}

TEST(RealisationsForPower, AnEffectTooSmallForTheCapIsReportedAsZeroNotAnAbort) {
  // Found by a 100-realisation study on two MPI ranks with one-evaluation particles: the power
  // search reached R = 10⁵ (d2 = 4·10⁵), where GSL's F inverse aborted the process.
  const std::vector<double> means = {1.0, 1.0 + 1e-6, 1.0, 1.0};
  EXPECT_EQ(qsphere::dem::realisations_for_power(means, 1.0), 0u);
  // At the cap the effect (λ = R·Σ(μ − μ̄)²/σ² ≈ 7.5·10⁻⁸) is next to none: the power is the level.
  EXPECT_NEAR(qsphere::dem::anova_power(means, 1.0, 100000), 0.05, 1e-6);
}
