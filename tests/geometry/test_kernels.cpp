// The shared numerical kernels against brute force or closed forms: the trigonometric root solve
// and the clipping of a circle by constraints (kept_arcs, any_kept, ArcClipper), the bracketed
// median, and the equal-width histogram (edges, empty range, bin lookup, the goal g).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/base/bracketed_median.hpp"
#include "geometry/base/histogram.hpp"

namespace {

using namespace qsphere;
using arcs::TrigConstraint;
constexpr double kTwoPi = 2 * std::numbers::pi;

double g_of(const TrigConstraint& g, double t) { return g.A * std::cos(t) + g.B * std::sin(t) - g.C; }

TEST(TrigRoots, RootsSatisfyTheEquationAndNoneWhereTheLineMissesTheCircle) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  int cut = 0;
  for (int i = 0; i < 10000; ++i) {
    const double A = u(rng), B = u(rng), C = u(rng);
    const arcs::TrigRoots r = arcs::trig_roots(A, B, C);
    EXPECT_EQ(r.cuts, std::abs(C) < std::hypot(A, B));
    if (!r.cuts) continue;
    ++cut;
    // Both roots solve A cos t + B sin t = C to rounding: the residual of an O(1) expression
    // whose terms are O(R) is a few ulps of R, amplified near tangency by nothing (the value,
    // not t, is tested).
    for (double t : {r.phi + r.delta, r.phi - r.delta})
      EXPECT_NEAR(A * std::cos(t) + B * std::sin(t), C, 1e-14 * (1 + r.R)) << A << " " << B << " " << C;
  }
  EXPECT_GT(cut, 3000);  // the draw exercises both branches
  EXPECT_FALSE(arcs::trig_roots(0, 0, 0).cuts);
  EXPECT_FALSE(arcs::trig_roots(NAN, 1, 0).cuts);
  EXPECT_FALSE(arcs::trig_roots(1, 0, 1).cuts);  // tangency: no sign change
}

TEST(TrigRoots, CrossingsInAnIntervalAreTheSignChangesOfASampledScan) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), t0d(-10, 10), len(0.1, kTwoPi);
  for (int i = 0; i < 2000; ++i) {
    const double A = u(rng), B = u(rng), C = u(rng), t0 = t0d(rng), t1 = t0 + len(rng);
    std::vector<double> x;
    arcs::trig_crossings(A, B, C, t0, t1, x);
    // Brute force: sign changes of f on a fine scan (a crossing within 1e-4 rad of an end or of
    // another crossing is ambiguous for a scan at that step: such draws are skipped).
    const TrigConstraint g{A, B, C, 0};
    const int n = 20000;
    int changes = 0;
    bool ambiguous = false;
    for (double r : x) {
      EXPECT_GT(r, t0);
      EXPECT_LT(r, t1);
      EXPECT_NEAR(g_of(g, r), 0, 1e-13);
      ambiguous |= r - t0 < 1e-3 || t1 - r < 1e-3;
    }
    if (x.size() == 2) ambiguous |= std::abs(x[0] - x[1]) < 1e-3;
    for (int k = 0; k < n; ++k) {
      const double a = t0 + (t1 - t0) * k / n, b = t0 + (t1 - t0) * (k + 1) / n;
      changes += (g_of(g, a) < 0) != (g_of(g, b) < 0);
    }
    if (!ambiguous) {
      EXPECT_EQ(std::size_t(changes), x.size()) << A << " " << B << " " << C << " " << t0 << " " << t1;
    }
  }
}

// kept_arcs against a dense scan of where every constraint holds.
TEST(ArcClipping, KeptArcsAreWhereEveryConstraintHoldsAndAnyKeptAgrees) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> count(0, 6);
  for (int i = 0; i < 3000; ++i) {
    std::vector<TrigConstraint> cons;
    const int m = count(rng);
    for (int k = 0; k < m; ++k) cons.push_back({u(rng), u(rng), 0.8 * u(rng), k});
    const auto kept = arcs::kept_arcs(cons);
    const int n = 4096;
    int inside_scan = 0, inside_arcs = 0, disagree = 0;
    for (int s = 0; s < n; ++s) {
      const double t = (s + 0.5) * kTwoPi / n;
      bool holds = true;
      for (const auto& g : cons) holds &= g_of(g, t) >= 0;
      bool in = false;
      for (const auto& a : kept) in |= (t >= a.t0 && t <= a.t1) || (t + kTwoPi >= a.t0 && t + kTwoPi <= a.t1);
      inside_scan += holds;
      inside_arcs += in;
      // A sample within 1e-9 of a constraint's zero may round either way.
      bool near_zero = false;
      for (const auto& g : cons) near_zero |= std::abs(g_of(g, t)) < 1e-9;
      disagree += holds != in && !near_zero;
    }
    EXPECT_EQ(disagree, 0) << "draw " << i;
    for (const auto& a : kept) {
      EXPECT_LT(a.t0, a.t1);
      EXPECT_LE(a.t1 - a.t0, kTwoPi);
    }
    // any_kept is kept_arcs non-empty (up to pieces of measure zero, which neither reports).
    EXPECT_EQ(arcs::any_kept(cons), !kept.empty()) << "draw " << i;
    EXPECT_EQ(arcs::any_kept(cons, 2), !kept.empty()) << "draw " << i;
    // The clipper is conservative: empty only where nothing is kept.
    arcs::ArcClipper clip;
    for (const auto& g : cons) clip.add(g);
    if (clip.empty()) {
      EXPECT_TRUE(kept.empty()) << "draw " << i;
    }
    (void)inside_scan;
    (void)inside_arcs;
  }
}

TEST(ArcClipping, AWholeCircleAndAnEmptyOne) {
  EXPECT_EQ(arcs::kept_arcs({}).size(), 1u);
  const auto whole = arcs::kept_arcs({{0, 0, -1, 0}});  // −C = 1 > 0 everywhere
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].t1 - whole[0].t0, kTwoPi);
  EXPECT_TRUE(arcs::kept_arcs({{1, 0, 2, 0}}).empty());  // cos t ≥ 2 nowhere
  EXPECT_TRUE(arcs::fails_everywhere({1, 0, 2, 0}));
  EXPECT_FALSE(arcs::fails_everywhere({1, 0, 1, 0}));  // a touch at t = 0: within the margin
}

TEST(ArcClipping, BreakpointsThatCoincideKeepNoWholeCircle) {
  // A triangle inscribed in the unit circle: the half-planes of its edges cross the circle in
  // pairs at its corners, so the breakpoints coincide (exactly, where one solve gives the same
  // double twice) and the circle lies outside the triangle everywhere else. The kept set has no
  // length; a zero-length kept piece once came out as the whole circle.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(0, kTwoPi);
  const std::vector<std::array<double, 3>> fixed{{0.0, kTwoPi / 3, 2 * kTwoPi / 3}, {std::numbers::pi / 2, 3.6, 5.8},
                                                 {0.3, 2.1, 4.0}};
  std::vector<std::array<double, 3>> corners = fixed;
  for (int i = 0; i < 200; ++i) {
    std::array<double, 3> a{angle(rng), angle(rng), angle(rng)};
    std::sort(a.begin(), a.end());
    corners.push_back(a);
  }
  for (const auto& c : corners) {
    std::vector<TrigConstraint> cons;
    for (int e = 0; e < 3; ++e) {
      const double p = c[e], q = c[(e + 1) % 3];
      // Inward normal of the chord p → q (counter-clockwise corners): m = ẑ × (q − p).
      const double px = std::cos(p), py = std::sin(p), dx = std::cos(q) - px, dy = std::sin(q) - py;
      const double mx = -dy, my = dx;
      cons.push_back({mx, my, mx * px + my * py, e});  // m·(x − p) ≥ 0 with x = (cos t, sin t)
    }
    double length = 0;
    for (const auto& k : arcs::kept_arcs(cons)) length += k.t1 - k.t0;
    EXPECT_LT(length, 1e-9) << c[0] << " " << c[1] << " " << c[2];
  }
}

// The median of a known distribution: the uniform density on [0, 1] and a triangular one
// (CDF x² on [0, 1]: median 1/√2), with masses given exactly per band, as the exact statistics
// give them.
TEST(BracketedMedian, FindsTheMedianOfClosedFormDistributions) {
  auto masses_of = [](auto cdf) {
    return [cdf](const std::vector<double>& e, int) {
      std::vector<double> v{cdf(e[1]) - cdf(-1.0)};
      for (std::size_t j = 1; j + 1 < e.size(); ++j) v.push_back(cdf(e[j + 1]) - cdf(e[j]));
      return v;
    };
  };
  auto clamp01 = [](double x) { return std::clamp(x, 0.0, 1.0); };
  // Four rounds of 32 bands narrow to 1e-6 of the bracket; inside, linear interpolation of a
  // smooth CDF errs by O(width²): 1e-12 of the bracket for these.
  EXPECT_NEAR(bracketed_median(1.0, 0.0, 1.0, masses_of([&](double x) { return clamp01(x); })), 0.5, 1e-12);
  EXPECT_NEAR(bracketed_median(1.0, 0.0, 1.0, masses_of([&](double x) { return clamp01(x) * clamp01(x); })), std::sqrt(0.5), 1e-12);
  // A bracket wider than the support, and a total that is not 1.
  EXPECT_NEAR(bracketed_median(2.0, -0.5, 3.0, masses_of([&](double x) { return 2 * clamp01(x); })), 0.5, 1e-11);
  // A degenerate bracket: its midpoint.
  EXPECT_EQ(bracketed_median(1.0, 0.25, 0.25, masses_of([&](double x) { return clamp01(x); })), 0.25);
}

TEST(Histogram, EdgesBinsAndTheEmptyRangeRule) {
  const auto e = equal_edges(0.0, 1.0, 4);
  ASSERT_EQ(e.size(), 5u);
  EXPECT_EQ(e.front(), 0.0);
  EXPECT_EQ(e[2], 0.5);
  EXPECT_EQ(e.back(), 1.0);
  EXPECT_EQ(bin_index(e, 0.0), 0);
  EXPECT_EQ(bin_index(e, 0.25), 1);  // an inner edge belongs to the bin above it
  EXPECT_EQ(bin_index(e, 0.9999), 3);
  EXPECT_EQ(bin_index(e, 1.0), 3);  // the last bin is closed
  EXPECT_EQ(bin_index(e, -1e-300), -1);
  EXPECT_EQ(bin_index(e, 1.0000001), -1);
  EXPECT_EQ(bin_index(e, NAN), -1);
  // One rule for an empty range: every value lo lands in bin 0 of a range just wide enough.
  for (double lo : {0.0, 1.0, -3e5, 1e-300}) {
    const EqualBins b(lo, lo, 20);
    EXPECT_GT(b.hi, b.lo);
    EXPECT_EQ(b.bin(lo), 0) << lo;
    EXPECT_EQ(b.edges.size(), 21u);
  }
  // EqualBins tests the range itself: a value equal to hi is in the last bin even where the
  // computed last edge rounds below hi.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.1, 10);
  for (int i = 0; i < 1000; ++i) {
    const double lo = u(rng), hi = lo + u(rng);
    const EqualBins b(lo, hi, 37);
    EXPECT_EQ(b.bin(hi), 36);
    EXPECT_EQ(b.bin(lo), 0);
    // Away from edges the lookup is the arithmetic floor((v − lo)/(hi − lo)·B).
    const double v = lo + (hi - lo) * (std::floor(u(rng) * 3.7) + 0.5) / 37;
    EXPECT_EQ(b.bin(v), int((v - lo) / (hi - lo) * 37));
  }
}

TEST(Histogram, GoalIsTheL1DistanceOverCommonBins) {
  const std::vector<double> a{0.5, 0.25, 0.25}, b{0.25, 0.25, 0.5, 1.0};
  EXPECT_DOUBLE_EQ(histogram_l1(a, b), 0.5);
  EXPECT_DOUBLE_EQ(histogram_l1(a, a), 0.0);
  const std::vector<long> counts{2, 1, 1};
  EXPECT_DOUBLE_EQ(histogram_l1(std::span<const double>(b), std::span<const long>(counts), 4.0), 0.5);
  EXPECT_DOUBLE_EQ(histogram_l1(std::span<const double>(a), std::span<const long>(counts), 4.0), 0.0);
}

}  // namespace
