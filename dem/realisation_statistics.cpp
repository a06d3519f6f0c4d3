// Realisation statistics: spread, one-way ANOVA with η² intervals, trend, power. Units of the
// values. Thread-safety: pure functions (GSL special functions and distributions only).
#include "dem/realisation_statistics.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/base/error.hpp"

namespace qsphere::dem {

namespace {

// x ≥ 0 where the monotone `tail` (a CDF, or a tail probability when `decreasing`) equals p:
// the bracket doubles from [0, 1], then bisection until the midpoint is one of its ends (the last
// bit). GSL's inverses (betainv behind the F, the chi-square's) fail to converge for degrees of
// freedom near 10⁵ and above and then abort through GSL's error handler.
template <class Tail>
double invert_tail(Tail tail, double p, bool decreasing) {
  auto below = [&](double x) { return decreasing ? tail(x) > p : tail(x) < p; };  // x is left of the root
  // Bounds, for any p: doubling stops before overflow (1e300 ≈ 2^997, far past any quantile
  // asked for); halving [0, 2^997] to the spacing of the smallest doubles takes under 2100 steps
  // (997 above 1 plus 1074 below), so 2200 never cuts a search short.
  double lo = 0, hi = 1;
  while (below(hi) && hi < 1e300) lo = hi, hi *= 2;
  for (int i = 0; i < 2200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (below(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double chisq_quantile(double p, double df) {
  return invert_tail([df](double x) { return gsl_cdf_chisq_P(x, df); }, p, false);
}
double mean_of(std::span<const double> x) {
  double s = 0;
  for (double v : x) s += v;
  return s / double(x.size());
}

// The λ ≥ 0 with noncentral_f_cdf(f; d1, d2, λ) = target, by bisection: the CDF falls with λ.
// 0 when even λ = 0 leaves the CDF below the target.
double lambda_for(double f, double d1, double d2, double target) {
  if (noncentral_f_cdf(f, d1, d2, 0.0) <= target) return 0.0;
  double lo = 0, hi = 1;
  while (noncentral_f_cdf(f, d1, d2, hi) > target) {
    lo = hi;
    hi *= 2;
    if (hi > 1e12) return hi;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-10 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (noncentral_f_cdf(f, d1, d2, mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

RealisationSpread realisation_spread(std::span<const double> means, std::span<const double> ses) {
  require(!means.empty() && means.size() == ses.size(), "realisation_spread", "means",
          "one mean and one standard error per realisation, at least one");
  for (std::size_t i = 0; i < means.size(); ++i)
    require(std::isfinite(means[i]) && std::isfinite(ses[i]) && ses[i] >= 0, "realisation_spread", "means",
            "finite means and finite, non-negative standard errors");
  RealisationSpread r;
  const std::size_t R = means.size();
  r.realisations = R;
  r.mean = mean_of(means);
  double se2 = 0;
  for (double s : ses) se2 += s * s;
  r.se = std::sqrt(se2 / double(R));
  if (R < 2) {
    r.between_sd_ci_low = r.between_sd_ci_high = std::nan("");
    return r;
  }
  double ss = 0;
  for (double m : means) ss += (m - r.mean) * (m - r.mean);
  const double df = double(R - 1);
  r.between_sd = std::sqrt(ss / df);
  // (R − 1)s²/σ² ~ χ²_{R−1}: σ² lies in [(R−1)s²/χ²_{0.975}, (R−1)s²/χ²_{0.025}] with 95 %.
  r.between_sd_ci_low = std::sqrt(ss / chisq_quantile(0.975, df));
  r.between_sd_ci_high = std::sqrt(ss / chisq_quantile(0.025, df));
  const double s2 = ss / df, se2_mean = se2 / double(R);
  r.realisation_sd = std::sqrt(std::max(0.0, s2 - se2_mean));
  r.realisation_p_value = se2_mean > 0 ? gsl_cdf_chisq_Q(df * s2 / se2_mean, df) : (s2 > 0 ? 0.0 : 1.0);
  return r;
}

double noncentral_f_cdf(double f, double d1, double d2, double lambda) {
  require(d1 > 0 && d2 > 0 && lambda >= 0 && std::isfinite(d1) && std::isfinite(d2) && std::isfinite(lambda) && !std::isnan(f),
          "noncentral_f_cdf", "lambda", "needs finite d1, d2 > 0, a finite lambda >= 0 and f not NaN");
  if (!(f > 0)) return 0.0;
  if (std::isinf(f)) return 1.0;
  const double x = d1 * f / (d1 * f + d2);
  if (lambda <= 0) return gsl_cdf_beta_P(x, 0.5 * d1, 0.5 * d2);
  // Σ_j Pois(j; λ/2)·I_x(d1/2 + j, d2/2) (I_x as the beta CDF, which, unlike gsl_sf_beta_inc,
  // returns underflows as 0 instead of calling the error handler), from the Poisson mode outwards until the weight left
  // (1 − Σ weights) is negligible; I_x ≤ 1 bounds the error by that weight.
  const double h = 0.5 * lambda, a = 0.5 * d1, b = 0.5 * d2;
  // The Poisson weights lie within 10√h + 50 of their mode (the rest weighs < 1e-20), and
  // I_x(a + j, b) falls with j: when it is negligible at the window's low end, so is the sum
  // (this also keeps huge λ, beyond the integers a double holds, in bounded work).
  const double j_lo = std::max(0.0, std::floor(h - 10 * std::sqrt(h) - 50));
  const double at_lo = gsl_cdf_beta_P(x, a + j_lo, b);
  if (at_lo < 1e-17) return at_lo;
  // Beyond 1e15 the window is 10⁻⁷ of h wide, and the integers no longer fit: its upper bound.
  if (h > 1e15) return at_lo;
  const auto j0 = std::int64_t(std::floor(h));
  auto weight = [&](std::int64_t j) { return std::exp(-h + double(j) * std::log(h) - std::lgamma(double(j) + 1.0)); };
  double sum = 0, wsum = 0;
  for (std::int64_t j = j0; j >= std::int64_t(j_lo); --j) {
    const double w = weight(j);
    sum += w * gsl_cdf_beta_P(x, a + double(j), b);
    wsum += w;
    if (w < 1e-17 && j < j0) break;
  }
  for (std::int64_t j = j0 + 1;; ++j) {
    const double w = weight(j);
    const double I = gsl_cdf_beta_P(x, a + double(j), b);
    sum += w * I;
    wsum += w;
    // Done when the weight left is negligible, or the terms left are (I falls with j).
    if ((w < 1e-17 && 1.0 - wsum < 1e-14) || I < 1e-17 || double(j) > h + 10 * std::sqrt(h) + 50) break;
  }
  return std::clamp(sum, 0.0, 1.0);
}

OneWayAnova one_way_anova(const std::vector<std::vector<double>>& groups) {
  OneWayAnova a;
  a.groups = groups.size();
  double total = 0;
  for (const auto& g : groups) {
    require(!g.empty(), "one_way_anova", "groups", "every group needs at least one observation");
    a.observations += g.size();
    for (double v : g) {
      require(std::isfinite(v), "one_way_anova", "groups", "observations must be finite");
      total += v;
    }
  }
  require(a.groups >= 2 && a.observations > a.groups, "one_way_anova", "groups",
          "needs at least two groups and more observations than groups");
  const double grand = total / double(a.observations);
  for (const auto& g : groups) {
    const double m = mean_of(g);
    a.ss_between += double(g.size()) * (m - grand) * (m - grand);
    for (double v : g) a.ss_within += (v - m) * (v - m);
  }
  a.df_between = double(a.groups - 1);
  a.df_within = double(a.observations - a.groups);
  const double ms_within = a.ss_within / a.df_within, sst = a.ss_between + a.ss_within;
  a.eta_squared = sst > 0 ? a.ss_between / sst : 0.0;
  a.omega_squared = sst > 0 ? std::max(0.0, (a.ss_between - a.df_between * ms_within) / (sst + ms_within)) : 0.0;
  if (ms_within <= 0) {  // no spread within groups: any difference is certain
    a.f = a.ss_between > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    a.p_value = a.ss_between > 0 ? 0.0 : 1.0;
    a.eta_squared_ci_low = a.eta_squared_ci_high = a.eta_squared;
    return a;
  }
  a.f = (a.ss_between / a.df_between) / ms_within;
  a.p_value = gsl_cdf_fdist_Q(a.f, a.df_between, a.df_within);
  const double n = double(a.observations);
  const double l_lo = lambda_for(a.f, a.df_between, a.df_within, 0.975);
  const double l_hi = lambda_for(a.f, a.df_between, a.df_within, 0.025);
  a.eta_squared_ci_low = l_lo / (l_lo + n);
  a.eta_squared_ci_high = l_hi / (l_hi + n);
  return a;
}

LinearTrend linear_trend(std::span<const double> x, std::span<const double> y) {
  require(x.size() == y.size() && x.size() >= 3, "linear_trend", "x", "needs at least three (x, y) pairs");
  LinearTrend t;
  t.n = x.size();
  const double mx = mean_of(x), my = mean_of(y);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  require(sxx > 0, "linear_trend", "x", "needs at least two distinct x");
  t.slope = sxy / sxx;
  t.intercept = my - t.slope * mx;
  double sse = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - t.intercept - t.slope * x[i];
    sse += r * r;
  }
  const double df = double(t.n - 2);
  t.slope_se = std::sqrt(sse / df / sxx);
  t.p_value = t.slope_se > 0 ? 2 * gsl_cdf_tdist_Q(std::abs(t.slope) / t.slope_se, df) : (t.slope != 0 ? 0.0 : 1.0);
  return t;
}

double f_critical_value(double alpha, double d1, double d2) {
  require(alpha > 0 && alpha < 1 && d1 > 0 && d2 > 0, "f_critical_value", "alpha", "needs 0 < alpha < 1 and d1, d2 > 0");
  return invert_tail([=](double x) { return gsl_cdf_fdist_Q(x, d1, d2); }, alpha, true);
}

double anova_power(std::span<const double> means, double sd, std::size_t R, double alpha) {
  require(means.size() >= 2 && sd > 0 && R >= 2, "anova_power", "means", "needs two group means, sd > 0 and R >= 2");
  const double k = double(means.size()), mu = mean_of(means);
  double delta = 0;
  for (double m : means) delta += (m - mu) * (m - mu);
  delta /= sd * sd;
  const double d1 = k - 1, d2 = k * double(R - 1);
  return 1.0 - noncentral_f_cdf(f_critical_value(alpha, d1, d2), d1, d2, double(R) * delta);
}

std::size_t realisations_for_power(std::span<const double> means, double sd, double alpha, double power,
                                   std::size_t max_r) {
  require(means.size() >= 2 && sd > 0, "realisations_for_power", "means", "needs two group means and sd > 0");
  const double mu = mean_of(means);
  double spread = 0;
  for (double m : means) spread += (m - mu) * (m - mu);
  if (!(spread > 0)) return 0;
  auto power_at = [&](std::size_t R) { return anova_power(means, sd, R, alpha); };
  // Power rises with R: double until it suffices, then bisect.
  std::size_t lo = 1, hi = 2;
  while (power_at(hi) < power) {
    lo = hi;
    hi *= 2;
    if (hi > max_r) return power_at(max_r) >= power ? max_r : 0;
  }
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (power_at(mid) >= power ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace qsphere::dem
