// The median of a distribution known through band masses: bracket it, split the bracket into
// bands, keep the band that holds half the mass, and interpolate inside the last one. Used by the
// exact radial-depth and support-depth medians. Units of the variable as given. Thread-safety:
// pure function (calls `masses` from the calling thread).
#pragma once

#include <algorithm>
#include <vector>

namespace qsphere {

/// Bands per round and rounds: four rounds narrow the bracket by 32⁴ ≈ 1e6 (to ~1e-7 R for the
/// reference particle); inside it the CDF is smooth, so the final linear interpolation errs by
/// O(width²) ~ 1e-14.
inline constexpr int kMedianBands = 32, kMedianRounds = 4;

/// The median of a distribution of mass `total` inside [lo, hi]. Each round builds the edges
/// {−1, lo + (hi − lo)·i/32 for i = 0…32} and calls masses(edges, round), which returns the mass
/// below edges[1] (in the band [−1, lo), anything below the bracket) followed by the 32 bands'
/// masses. Stops when the bracket is below 1e-13 wide.
template <class Masses>
double bracketed_median(double total, double lo, double hi, Masses&& masses) {
  constexpr int sub = kMedianBands;
  for (int round = 0; round < kMedianRounds && hi - lo > 1e-13; ++round) {
    std::vector<double> edges{-1.0};
    for (int i = 0; i <= sub; ++i) edges.push_back(lo + (hi - lo) * i / sub);
    const std::vector<double> v = masses(edges, round);
    double cum = v[0];
    int j = 0;
    for (; j < sub; ++j) {
      if (cum + v[1 + j] >= 0.5 * total) break;
      cum += v[1 + j];
    }
    j = std::min(j, sub - 1);
    const double nlo = edges[j + 1], nhi = edges[j + 2];
    if (round == kMedianRounds - 1 || nhi - nlo <= 1e-13) {
      // The CDF is smooth inside so narrow a band: linear interpolation is exact to O(width²).
      const double w = v[1 + j];
      return nlo + (nhi - nlo) * (w > 0 ? std::clamp((0.5 * total - cum) / w, 0.0, 1.0) : 0.5);
    }
    lo = nlo;
    hi = nhi;
  }
  return 0.5 * (lo + hi);
}

}  // namespace qsphere
