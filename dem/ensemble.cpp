// Parallel impact ensembles and their statistics. SI units. Thread-safety: see the header.
#include "dem/ensemble.hpp"

#include "geometry/base/error.hpp"

#include <gsl/gsl_cdf.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dem/orientation.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/histogram.hpp"

namespace qsphere::dem {

Eigen::Quaterniond ensemble_orientation(OrientationSampling how, std::uint64_t seed, std::uint64_t i) {
  constexpr std::uint64_t kStream = 0x1a4ac7;  // the impact-orientation stream
  const double u1 = counter_uniform(seed, kStream, 3 * i), u2 = counter_uniform(seed, kStream, 3 * i + 1),
               u3 = counter_uniform(seed, kStream, 3 * i + 2);
  if (how == OrientationSampling::paper_angles) return paper_angles_rotation(std::numbers::pi * u1, 2 * std::numbers::pi * u2);
  return uniform_rotation(u1, u2, u3);
}

std::vector<ImpactResult> run_ensemble(const ImpactEngine& engine, std::span<const Eigen::Quaterniond> q,
                                       const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<ImpactResult> out(q.size());
  tbb::enumerable_thread_specific<ImpactEngine::Workspace> ws;
  const std::size_t chunk = progress ? 2048 : q.size();
  for (std::size_t b = 0; b < q.size(); b += chunk) {
    const std::size_t e = std::min(q.size(), b + chunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(b, e, 16), [&](const tbb::blocked_range<std::size_t>& r) {
      auto& w = ws.local();
      for (std::size_t i = r.begin(); i < r.end(); ++i) out[i] = engine.run(q[i], w);
    });
    if (progress) progress(e, q.size());
  }
  return out;
}

double ks_distance(std::span<const double> a, std::span<const double> b) {
  if (a.empty() || b.empty()) return 0;
  std::vector<double> x(a.begin(), a.end()), y(b.begin(), b.end());
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  // Walk both sorted samples; at each distinct value step past all its copies in both, then compare.
  std::size_t i = 0, j = 0;
  double d = 0;
  while (i < x.size() && j < y.size()) {
    const double v = std::min(x[i], y[j]);
    while (i < x.size() && x[i] == v) ++i;
    while (j < y.size() && y[j] == v) ++j;
    d = std::max(d, std::abs(double(i) / double(x.size()) - double(j) / double(y.size())));
  }
  return d;
}

Statistic describe(std::span<const double> x) {
  Statistic s;
  s.n = x.size();
  if (x.empty()) return s;
  // Two passes (mean, then squared deviations) in index order: deterministic and accurate.
  double sum = 0;
  s.min = s.max = x[0];
  for (double v : x) {
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  s.mean = sum / double(x.size());
  if (x.size() < 2) return s;
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / double(x.size() - 1));
  s.ci95 = gsl_cdf_tdist_Pinv(0.975, double(x.size() - 1)) * s.sd / std::sqrt(double(x.size()));
  return s;
}

Histogram histogram(std::span<const double> x, double lo, double hi, std::size_t bins) {
  require(bins > 0, "histogram", "bins", "must be > 0");
  require(hi >= lo, "histogram", "range", "needs hi >= lo");
  Histogram h;
  const EqualBins b(lo, hi, bins);
  h.edges = b.edges;
  h.counts.assign(bins, 0);
  for (double v : x)
    if (const int j = b.bin(v); j >= 0) h.counts[std::size_t(j)]++;
  return h;
}

}  // namespace qsphere::dem
