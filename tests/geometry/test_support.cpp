// The support function and its exact owner regions: closed forms (one sphere, two equal and two
// unequal spheres, a dominated sphere), sums over the reference's regions, exact against sampled.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/base/error.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/statistics/support_statistics.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

TEST(Support, PointAndGapByBruteForce) {
  const Particle p = make_particle({{0.3, 0, 0, 0.5}, {-0.2, 0, 0, 0.6}});
  const SupportPoint a = support_point(p, Eigen::Vector3d::UnitX());
  EXPECT_EQ(a.owner, 0u);
  EXPECT_EQ(a.runner_up, 1u);
  EXPECT_DOUBLE_EQ(a.h, 0.8);
  EXPECT_DOUBLE_EQ(a.gap, 0.8 - 0.4);
  EXPECT_TRUE(a.contact.isApprox(Eigen::Vector3d(0.8, 0, 0)));
  const SupportPoint b = support_point(p, -Eigen::Vector3d::UnitX());
  EXPECT_EQ(b.owner, 1u);
  EXPECT_DOUBLE_EQ(b.h, 0.8);
}

TEST(Support, OneSphereOwnsEverything) {
  // Off-centre ball: h(d) = X·d + r, depth 1 − h ranges over [1 − |X| − r, 1 + |X| − r], and under
  // the solid-angle measure X̂·d is uniform on [−1, 1]: mean depth 1 − r.
  const double a = 0.3, r = 0.6;
  const SupportRegions s = support_regions(make_particle({{0, 0, a, r}}));
  for (Measure m : {Measure::SolidAngle, Measure::PaperAngles}) {
    SupportOptions o;
    o.measure = m;
    o.bins = 10;
    const SupportStatistics st = support_statistics(s, o);
    ASSERT_EQ(st.owners.size(), 1u);
    EXPECT_NEAR(st.owners[0].solid_angle, 4 * kPi, 1e-12);
    EXPECT_NEAR(st.owners[0].probability, 1.0, 1e-12);
    EXPECT_NEAR(st.depth_max, 1 + a - r, 1e-15);
    EXPECT_NEAR(st.radius_mean, r, 1e-12);
    if (m == Measure::SolidAngle) {
      EXPECT_NEAR(st.depth_mean, 1 - r, 1e-12);
      EXPECT_NEAR(st.depth_median, 1 - r, 1e-10);
      // The depth is uniform on [1 − a − r, 1 + a − r]; bins span [0, depth_max].
      for (std::size_t b = 0; b < st.depth_p.size(); ++b) {
        const double lo = std::max(st.depth_edges[b], 1 - a - r), hi = std::min(st.depth_edges[b + 1], 1 + a - r);
        EXPECT_NEAR(st.depth_p[b], std::max(0.0, hi - lo) / (2 * a), 1e-12) << b;
      }
    } else {
      // The paper's angles with X on +z: φ uniform, depth = 1 − r − a cos φ; mean 1 − r (cos φ
      // averages 0 over [0, π]), median 1 − r (φ = π/2).
      EXPECT_NEAR(st.depth_mean, 1 - r, 1e-12);
      EXPECT_NEAR(st.depth_median, 1 - r, 1e-10);
    }
  }
}

TEST(Support, TwoEqualSpheresShareTheSphereEvenly) {
  const SupportRegions s = support_regions(make_particle({{0.4, 0.1, -0.2, 0.5}, {-0.4, -0.1, 0.2, 0.5}}));
  const SupportStatistics st = support_statistics(s, {});
  ASSERT_EQ(st.owners.size(), 2u);
  EXPECT_NEAR(st.owners[0].solid_angle, 2 * kPi, 1e-12);
  EXPECT_NEAR(st.owners[1].solid_angle, 2 * kPi, 1e-12);
  ASSERT_EQ(s.patches[0].arcs.size(), 1u) << "each region holds its own copy of the tie";
  const PatchArc& tie = s.arcs[s.patches[0].arcs[0]];
  EXPECT_EQ(tie.v0, -1) << "a whole great circle";
  EXPECT_NEAR(tie.circle.centre.norm(), 0, 1e-15);
}

TEST(Support, TwoUnequalSpheresMeetOnTheClosedFormCircle) {
  // Balls (±c ẑ, r₁ > r₂ below): the larger (at +c) owns the cap cos φ ≥ (r₂ − r₁)/(2c), i.e. the
  // solid angle 2π(1 + (r₁ − r₂)/(2c)); under the paper's angles its probability is φ*/π with
  // cos φ* = (r₂ − r₁)/(2c).
  const double c = 0.3, r1 = 0.6, r2 = 0.5;
  const SupportRegions s = support_regions(make_particle({{0, 0, c, r1}, {0, 0, -c, r2}}));
  ASSERT_EQ(s.patches[0].arcs.size(), 1u);
  const PatchArc& tie = s.arcs[s.patches[0].arcs[0]];
  const double x = (r2 - r1) / (2 * c);
  EXPECT_NEAR(tie.circle.centre.z(), x, 1e-15);
  EXPECT_NEAR(tie.circle.radius, std::sqrt(1 - x * x), 1e-15);
  const SupportStatistics st = support_statistics(s, {});
  EXPECT_NEAR(st.owners[0].solid_angle, 2 * kPi * (1 - x), 1e-12);
  EXPECT_NEAR(st.owners[1].solid_angle, 2 * kPi * (1 + x), 1e-12);
  SupportOptions o;
  o.measure = Measure::PaperAngles;
  const SupportStatistics sp = support_statistics(s, o);
  EXPECT_NEAR(sp.owners[0].probability, std::acos(x) / kPi, 1e-12);
  EXPECT_NEAR(sp.owners[1].probability, 1 - std::acos(x) / kPi, 1e-12);
}

TEST(Support, ADominatedSphereOwnsNothing) {
  const SupportRegions s = support_regions(make_particle({{0, 0, 0, 0.9}, {0.3, 0, 0, 0.5}, {0.5, 0, 0, 0.2}}));
  // Ball 2 lies inside ball 1 (0.5 − 0.2 ≥ 0.2), ball 1 inside ball 0 (0.9 − 0.5 ≥ 0.3).
  EXPECT_EQ(s.patches[2].state, PatchState::Buried);
  const SupportStatistics st = support_statistics(s, {});
  double total = 0;
  for (const auto& w : st.owners) {
    EXPECT_NE(w.index, 2u);
    total += w.solid_angle;
  }
  EXPECT_NEAR(total, 4 * kPi, 1e-12);
}

TEST(Support, ReferenceRegionsTileTheSphereAndAgreeWithSampling) {
  const Particle ref = generate_regular_particle({}).particle;
  const SupportRegions s = support_regions(ref);
  for (Measure m : {Measure::SolidAngle, Measure::PaperAngles}) {
    SupportOptions o;
    o.measure = m;
    o.bins = 20;
    const SupportStatistics st = support_statistics(s, o);
    EXPECT_NEAR(st.probability_total, 1.0, 1e-12);
    EXPECT_NEAR(st.solid_angle_total, 4 * kPi, 1e-12);
    double psum = 0;
    for (double p : st.depth_p) psum += p;
    EXPECT_NEAR(psum, 1.0, 1e-12);
    // Sampled on 2·10⁵ lattice directions: a lattice's error here is ~1/M per owner (a region's
    // boundary crosses ~√M cells of area 1/M), so 2e-4 is generous and still resolves every
    // region's probability (~1/300).
    const SupportStatistics sm = sampled_support_statistics(ref, o, 200000);
    ASSERT_EQ(sm.owners.size(), st.owners.size());
    for (std::size_t i = 0; i < st.owners.size(); ++i) {
      EXPECT_EQ(sm.owners[i].index, st.owners[i].index);
      EXPECT_NEAR(sm.owners[i].probability, st.owners[i].probability, 2e-4) << i;
    }
    EXPECT_NEAR(sm.depth_mean, st.depth_mean, 1e-5);
    EXPECT_LE(sm.depth_max, st.depth_max + 1e-15) << "no sample lies deeper than the exact deepest support";
    EXPECT_GT(sm.depth_max, st.depth_max - 2e-3);
  }
}

TEST(Support, BadOptionsAreRejected) {
  const SupportRegions s = support_regions(make_particle({{0, 0, 0, 1}}));
  SupportOptions o;
  o.bins = 0;
  EXPECT_THROW(support_statistics(s, o), InputError);
}

namespace {
// Exact probabilities against the measure's lattice of 2·10⁵ directions (error ~1e-4 per owner,
// a region's boundary crossing ~√M lattice cells): 1e-3 is a loose but resolving bound. The
// sampled depth histogram's edges follow its own deepest sample, short of the exact deepest
// support, which shifts its bins by ~2e-3 here (measured; it halves as M grows tenfold): 5e-3.
void expect_like_sampling(const Particle& p, const SupportRegions& s) {
  for (Measure m : {Measure::SolidAngle, Measure::PaperAngles}) {
    SupportOptions o;
    o.measure = m;
    o.bins = 8;
    const SupportStatistics st = support_statistics(s, o), sm = sampled_support_statistics(p, o, 200000);
    EXPECT_NEAR(st.probability_total, 1.0, 1e-12);
    double psum = 0;
    for (double q : st.depth_p) psum += q;
    EXPECT_NEAR(psum, 1.0, 1e-12);
    for (const auto& w : st.owners) {
      double q = 0;
      for (const auto& v : sm.owners)
        if (v.index == w.index) q = v.probability;
      EXPECT_NEAR(w.probability, q, 1e-3) << "owner " << w.index << (m == Measure::PaperAngles ? " (paper)" : "");
    }
    for (std::size_t b = 0; b < st.depth_p.size(); ++b) EXPECT_NEAR(st.depth_p[b], sm.depth_p[b], 5e-3) << b;
  }
}
}  // namespace

TEST(Support, ATieCircleThroughThePolesSplitsTheSphereInTwo) {
  // The tie of two equal spheres on the x-axis is the great circle x = 0 through ±z, where the
  // frame's azimuth is singular: each region must still get exactly one half, in both measures.
  const Particle p = make_particle({{0.5, 0, 0, 0.5}, {-0.5, 0, 0, 0.5}});
  const SupportRegions s = support_regions(p);
  for (Measure m : {Measure::SolidAngle, Measure::PaperAngles}) {
    SupportOptions o;
    o.measure = m;
    const SupportStatistics st = support_statistics(s, o);
    ASSERT_EQ(st.owners.size(), 2u);
    EXPECT_NEAR(st.owners[0].probability, 0.5, 1e-12);
    EXPECT_NEAR(st.owners[1].probability, 0.5, 1e-12);
  }
  expect_like_sampling(p, s);
}

TEST(Support, ThreeRegionsMeetingAtTheSouthPoleShareItsWedges) {
  // Three equal spheres level below O meet in a vertex at −z; a fourth above closes the top.
  Particle p = make_particle({{0, 0, 0.35, 0.5}});
  for (int i = 0; i < 3; ++i) {
    const double a = 2 * kPi * i / 3;
    p.spheres.push_back({Eigen::Vector3d(0.3 * std::cos(a), 0.3 * std::sin(a), -0.3), 0.5});
  }
  const SupportRegions s = support_regions(p);
  const SupportStatistics st = support_statistics(s, {});
  ASSERT_EQ(st.owners.size(), 4u);
  EXPECT_NEAR(st.owners[1].probability, st.owners[2].probability, 1e-12) << "threefold symmetry";
  EXPECT_NEAR(st.owners[1].probability, st.owners[3].probability, 1e-12);
  expect_like_sampling(p, s);
}

TEST(Support, TheMiddleOfACollinearRodOwnsNothing) {
  // h_middle = (h_left + h_right)/2 ≤ their maximum: it ties on the circle x = 0 only.
  const Particle p = make_particle({{-0.5, 0, 0, 0.4}, {0, 0, 0, 0.4}, {0.5, 0, 0, 0.4}});
  const SupportRegions s = support_regions(p);
  for (Measure m : {Measure::SolidAngle, Measure::PaperAngles}) {
    SupportOptions o;
    o.measure = m;
    const SupportStatistics st = support_statistics(s, o);
    ASSERT_EQ(st.owners.size(), 2u) << "the middle subsphere owns a set of measure zero";
    EXPECT_EQ(st.owners[0].index, 0u);
    EXPECT_EQ(st.owners[1].index, 2u);
    EXPECT_NEAR(st.owners[0].probability, 0.5, 1e-12);
    EXPECT_NEAR(st.probability_total, 1.0, 1e-12);
  }
}

TEST(Support, ACentredCoreOwnsTheDeepestSupport) {
  // A centred sphere of 0.8R with six subspheres poking out along the axes: between them the core
  // owns the support at the constant depth 0.2R, the deepest (the top edge of the histogram, on
  // the tie circles of the core's region).
  Particle p = make_particle({{0, 0, 0, 0.8}});
  for (int axis = 0; axis < 3; ++axis)
    for (double sgn : {-1.0, 1.0}) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      c[axis] = 0.75 * sgn;
      p.spheres.push_back({c, 0.2});
    }
  const SupportRegions s = support_regions(p);
  const SupportStatistics st = support_statistics(s, {});
  EXPECT_NEAR(st.depth_max, 0.2, 1e-15);
  ASSERT_FALSE(st.owners.empty());
  EXPECT_EQ(st.owners[0].index, 0u);
  EXPECT_GE(st.depth_p.back(), st.owners[0].probability - 1e-12) << "the core's region lies in the deepest bin";
  double psum = 0;
  for (double q : st.depth_p) psum += q;
  EXPECT_NEAR(psum, 1.0, 1e-12) << "counted once, though its edge is the top edge";
  expect_like_sampling(p, s);
}
