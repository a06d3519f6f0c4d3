// Equal-width histograms, the one kernel of every histogram qsphere writes: the edges (with one
// rule for an empty range), the bin of a value, and the L1 distance between two histograms (the
// paper's goal g). Units of the binned quantity. Thread-safety: pure functions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

namespace qsphere {

/// [lo, hi] itself when hi > lo; an empty or reversed range (every value the same: a sphere's
/// depths, a constant column) becomes [lo, lo + max(1e-12, 1e-12 |lo|)], one degenerate bin wide
/// enough to hold lo.
inline std::pair<double, double> nonempty_range(double lo, double hi) {
  if (!(hi > lo)) hi = lo + std::max(1e-12, 1e-12 * std::abs(lo));
  return {lo, hi};
}

/// The bins + 1 edges lo + (hi − lo)·j/bins, j = 0…bins, of nonempty_range(lo, hi).
inline std::vector<double> equal_edges(double lo, double hi, std::size_t bins) {
  std::tie(lo, hi) = nonempty_range(lo, hi);
  std::vector<double> e(bins + 1);
  for (std::size_t j = 0; j <= bins; ++j) e[j] = lo + (hi - lo) * double(j) / double(bins);
  return e;
}

/// The one bin lookup: j with edges[j] ≤ v < edges[j + 1], clamped to the bins (the last bin
/// closed); for v already known to lie in the histogram's range.
inline int bin_search(std::span<const double> edges, double v) {
  return std::clamp(int(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin()) - 1, 0, int(edges.size()) - 2);
}

/// The bin of v, or −1 outside [edges.front(), edges.back()] or for NaN.
inline int bin_index(std::span<const double> edges, double v) {
  if (edges.size() < 2 || !(v >= edges.front() && v <= edges.back())) return -1;
  return bin_search(edges, v);
}

/// Equal-width bins over [lo, hi] (nonempty_range): the edges, and the bin of a value by the
/// range itself (hi exactly, where the computed last edge may round below it by an ulp).
struct EqualBins {
  double lo = 0, hi = 0;
  std::vector<double> edges;
  EqualBins(double lo_, double hi_, std::size_t bins) : edges(equal_edges(lo_, hi_, bins)) {
    std::tie(lo, hi) = nonempty_range(lo_, hi_);
  }
  std::size_t bins() const { return edges.size() - 1; }
  /// The bin of v, or −1 outside [lo, hi] or for NaN.
  int bin(double v) const { return v >= lo && v <= hi ? bin_search(edges, v) : -1; }
};

/// Σ_j |a_j − b_j| over the bins both have: the paper's goal g between two probability
/// histograms (×100: the histogram error in %).
inline double histogram_l1(std::span<const double> a, std::span<const double> b) {
  double g = 0;
  for (std::size_t j = 0; j < a.size() && j < b.size(); ++j) g += std::abs(a[j] - b[j]);
  return g;
}

/// The same g against a histogram of counts c over `total` samples (b_j = c_j / total), without
/// forming b: the optimiser's goal, once per proposal.
template <class Count>
double histogram_l1(std::span<const double> a, std::span<const Count> c, double total) {
  double g = 0;
  for (std::size_t j = 0; j < a.size() && j < c.size(); ++j) g += std::abs(a[j] - double(c[j]) / total);
  return g;
}

}  // namespace qsphere
