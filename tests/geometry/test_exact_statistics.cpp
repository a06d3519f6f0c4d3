// Exact statistics and mass properties: closed forms (one ball, two balls, three balls with a
// corner, a ball casting a hole), the reference particle against dense sampling and Monte Carlo,
// and the error estimate against a tighter run.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "geometry/statistics/depth_profile.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/regular_particle.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
constexpr double kPi = std::numbers::pi;

}  // namespace

TEST(ExactStatistics, OneBallMatchesEveryClosedForm) {
  const double a = 0.3, r = 0.7, k2 = r * r - a * a, k = std::sqrt(k2);
  const Particle p = make_particle({{0, 0, a, r}});
  ExactOptions o;
  o.bins = 12;
  const ExactProfile e = exact_profile(p, o);
  EXPECT_TRUE(e.graph.radial_graph);
  // Integrals converge to ~1e-15 (GK on a whole-sphere patch); 1e-13 allows summation rounding.
  constexpr double tol = 1e-13;
  EXPECT_NEAR(e.hole_fraction, 0.0, tol);
  EXPECT_NEAR(e.solid_angle.total, 4 * kPi, tol);
  EXPECT_NEAR(e.surface.total, 4 * kPi * r * r, tol);
  EXPECT_NEAR(e.solid_angle.z_mean, 1 - (r / 2 + k2 / (2 * a) * std::log((a + r) / k)), tol);
  EXPECT_NEAR(e.surface.z_mean, 1 - (r + a * a / (3 * r)), tol);  // mean distance to a sphere
  EXPECT_NEAR(e.z_max, 1 - (r - a), tol);
  EXPECT_NEAR(e.z_min, 1 - (r + a), tol);
  // Medians: half the solid angle lies above x = cos θ = 0, where ρ = k; half the area above
  // the sphere's equator (n·ẑ = 0), where |p| = √(a² + r²). The bisection stops at 1e-13 widths.
  EXPECT_NEAR(e.solid_angle.z_median, 1 - k, 1e-11);
  EXPECT_NEAR(e.surface.z_median, 1 - std::sqrt(a * a + r * r), 1e-11);
  // Bands: solid-angle zones x ∈ [x(ρ_hi), x(ρ_lo)], x(ρ) = (ρ² − k²)/(2aρ); surface zones in
  // c = n·ẑ with |p|² = a² + r² + 2arc, each of probability Δ/2.
  for (std::size_t j = 0; j < e.solid_angle.p.size(); ++j) {
    auto x_of = [&](double rho) { return std::clamp((rho * rho - k2) / (2 * a * rho), -1.0, 1.0); };
    auto c_of = [&](double rho) { return std::clamp((rho * rho - a * a - r * r) / (2 * a * r), -1.0, 1.0); };
    const double lo = 1 - e.edges[j + 1], hi = 1 - e.edges[j];
    EXPECT_NEAR(e.solid_angle.p[j], (x_of(hi) - x_of(lo)) / 2, 1e-12) << j;
    EXPECT_NEAR(e.surface.p[j], (c_of(hi) - c_of(lo)) / 2, 1e-12) << j;
  }
  const double rho_mean = 1 - e.solid_angle.z_mean;
  auto rho = [&](double x) { return a * x + std::sqrt(k2 + a * a * x * x); };
  EXPECT_NEAR(e.solid_angle.iso.Sq, std::sqrt(test::half_integral([&](double x) { return std::pow(rho(x) - rho_mean, 2); })), 1e-12);
  EXPECT_NEAR(e.solid_angle.iso.Sa, test::half_integral([&](double x) { return std::abs(rho(x) - rho_mean); }), 1e-12);
  const MassProperties m = mass_properties(p);
  const double V = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(m.volume, V, 1e-13);
  EXPECT_NEAR(m.area, 4 * kPi * r * r, 1e-13);
  EXPECT_NEAR((m.centroid - Eigen::Vector3d(0, 0, a)).norm(), 0.0, 1e-13);
  EXPECT_NEAR((m.inertia - 0.4 * V * r * r * Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-13);
}

TEST(ExactStatistics, TwoBallsCreaseLensAndAreas) {
  // Equal balls containing O at ±(d, 0, 0): the crease is the circle x = 0 of radius √(r² − d²);
  // the union's volume is two balls less the lens π(4r + D)(2r − D)²/12, D = 2d; its area is two
  // spheres less two caps of height r − d.
  const double d = 0.2, r = 0.8, D = 2 * d, k2 = r * r - d * d, k = std::sqrt(k2);
  const Particle p = make_particle({{d, 0, 0, r}, {-d, 0, 0, r}});
  const OuterSurface s = outer_surface(p);
  ASSERT_EQ(s.arcs.size(), 1u);
  EXPECT_EQ(s.arcs[0].v0, -1) << "a whole circle";
  EXPECT_NEAR(s.arcs[0].circle.radius, k, 1e-15);
  EXPECT_NEAR(s.arcs[0].circle.centre.norm(), 0.0, 1e-15);
  const ExactProfile e = exact_profile(p);
  EXPECT_NEAR(e.solid_angle.z_mean, 1 - (d / 2 + r / 2 + k2 / (2 * d) * std::log((d + r) / k)), 1e-13);
  EXPECT_NEAR(e.surface.total, 8 * kPi * r * r - 4 * kPi * r * (r - d), 1e-12);
  EXPECT_NEAR(e.z_max, 1 - k, 1e-14);
  const MassProperties m = mass_properties(p);
  EXPECT_NEAR(m.volume, 2 * 4.0 / 3.0 * kPi * r * r * r - kPi * (4 * r + D) * (2 * r - D) * (2 * r - D) / 12, 1e-12);
  EXPECT_NEAR(m.centroid.norm(), 0.0, 1e-13);
}

TEST(ExactStatistics, ThreeBallsMeetAtTwoCorners) {
  // Centres 0.3 from O, 120° apart in the xy plane, r = 0.7: the balls contain O, and their three
  // surfaces meet at (0, 0, ±√(r² − 0.09)), the deepest points; each crease runs corner to corner.
  const double a = 0.3, r = 0.7;
  Particle p;
  for (int k = 0; k < 3; ++k)
    p.spheres.push_back({a * Eigen::Vector3d(std::cos(2 * kPi * k / 3), std::sin(2 * kPi * k / 3), 0), r});
  const OuterSurface s = outer_surface(p);
  EXPECT_EQ(s.vertices.size(), 2u);
  EXPECT_EQ(s.arcs.size(), 3u);
  for (const auto& v : s.vertices) {
    EXPECT_NEAR(std::abs(v.p.z()), std::sqrt(r * r - a * a), 1e-15);
    for (const auto& sp : p.spheres) EXPECT_NEAR((v.p - sp.centre).norm(), r, 1e-15);
  }
  const ExactProfile e = exact_profile(p);
  EXPECT_TRUE(e.graph.radial_graph);
  EXPECT_NEAR(e.z_max, 1 - std::sqrt(r * r - a * a), 1e-14);
  EXPECT_NEAR(e.solid_angle.total, 4 * kPi, 1e-12);
  // Cross-check the volume by the star-shaped form ⅓∫ρ³dΩ sampled on 10⁶ Fibonacci rays (error
  // well below 1e-6 for this piecewise-smooth ρ).
  const RayCaster c(p);
  const DirectionSampler dirs{1000000, Measure::SolidAngle, false, 0};
  std::vector<double> rho(dirs.count);
  c.cast(dirs, 0, rho);
  double v = 0;
  for (double x : rho) v += x * x * x;
  EXPECT_NEAR(mass_properties(p).volume, v / 3 * 4 * kPi / double(dirs.count), 1e-6);
}

TEST(ExactStatistics, BallCastingAHoleIsReportedWithTheIceCreamConeVolume) {
  // A ball not containing O: rays meet it inside the cone of half angle asin(r/a); the particle
  // solid is that cone up to the tangent circle plus the ball beyond it.
  const double a = 0.7, r = 0.3, L = std::sqrt(a * a - r * r);
  const Particle p = make_particle({{0, 0, a, r}});
  const ExactProfile e = exact_profile(p);
  EXPECT_FALSE(e.graph.radial_graph);
  EXPECT_EQ(e.graph.exposed_silhouette_arcs, 1u);
  EXPECT_NEAR(e.hole_fraction, 1 - (1 - L / a) / 2, 1e-13);
  const double rc = r * L / a, dp = L * L / a, cap = r - r * r / a;  // tangent circle, plane, cap
  const double V = kPi * rc * rc * dp / 3 + 4.0 / 3.0 * kPi * r * r * r - kPi * cap * cap * (3 * r - cap) / 3;
  EXPECT_NEAR(mass_properties(p).volume, V, 1e-13);
}

TEST(ExactStatistics, NearCoincidentSubspheresKeepExactTotals) {
  // Regression: a second subsphere 1e-9 R off the first made its crease pass ~1e-9 from the
  // patch's south pole, and the point test there counted the whole-sphere term wrongly (total
  // solid angle 6π). Near-duplicates are merged (within 1e-8 r) and the south pole is decided by
  // the boundary's winding.
  for (double e : {1e-6, 1e-9, 1e-12}) {
    const Particle p = make_particle({{0, 0, 0.1, 0.8}, {e, 0, 0.1, 0.8}, {0.3, 0, 0, 0.6}});
    const ExactProfile x = exact_profile(p);
    EXPECT_TRUE(x.graph.radial_graph) << e << " " << x.graph.summary();
    EXPECT_NEAR(x.solid_angle.total, 4 * kPi, 1e-9) << e;
    ProfileOptions o;
    o.rays = 1000000;
    EXPECT_NEAR(x.solid_angle.z_mean, depth_profile(p, o).z_mean, 1e-6) << e;  // 1e6 Fibonacci rays
  }
}

TEST(ExactStatistics, BallPassingCloseToTheOriginStaysExact) {
  // Regression: with O 0.01 R inside the surface the solid-angle weight r²(p·n)/|p|³ peaks on a
  // scale of 0.02 rad at θ = π; fixed meridian pieces lost 4e-3 of the total solid angle while
  // reporting an error of 0. Graded pieces and the inner-rule estimate fix both.
  for (double gap : {0.03, 0.01, 0.001}) {
    const double a = 0.5 - gap / 2, r = 0.5 + gap / 2, k2 = r * r - a * a, k = std::sqrt(k2);
    const ExactProfile e = exact_profile(make_particle({{0, 0, a, r}}));
    EXPECT_NEAR(e.solid_angle.total, 4 * kPi, 1e-11) << gap;
    const double exact = 1 - (r / 2 + k2 / (2 * a) * std::log((a + r) / k));
    EXPECT_NEAR(e.solid_angle.z_mean, exact, 1e-12) << gap;
    EXPECT_LE(std::abs(e.solid_angle.z_mean - exact), e.solid_angle.z_mean_error + 1e-15) << gap;
  }
}

TEST(ExactStatistics, OverhangsAreFoundExactlyNotJustByProbes) {
  // A regular particle with large, deeply sunk subspheres folds under itself; the arrangement
  // finds overhanging crease arcs exactly (the probes found 2 of 2459 points).
  RegularParticleOptions ro;
  ro.n = 40;
  ro.radius = 0.4;
  ro.depth = 0.2;
  const OuterSurface s = outer_surface(generate_regular_particle(ro).particle);
  EXPECT_GT(s.overhang_crease_arcs + s.exposed_silhouette_arcs, 0u);
  const OuterSurface ref = outer_surface(generate_regular_particle({}).particle);
  EXPECT_EQ(ref.overhang_crease_arcs, 0u);
  EXPECT_EQ(ref.exposed_silhouette_arcs, 0u);
}

TEST(ExactStatistics, OverhangingClumpIsReported) {
  Particle p = test::random_particle(2, 30, 0.2, 0.5);
  p.spheres.push_back({Eigen::Vector3d::Zero(), 0.3});
  const ExactProfile e = exact_profile(p);
  EXPECT_FALSE(e.graph.radial_graph);
  EXPECT_NE(e.graph.summary().find("not a closed radial graph"), std::string::npos);
}

TEST(ExactStatistics, ReferenceAgreesWithTenMillionFibonacciRays) {
  const Particle p = generate_regular_particle({}).particle;
  const ExactProfile e = exact_profile(p);
  EXPECT_TRUE(e.graph.radial_graph);
  ProfileOptions o;
  o.rays = 10000000;
  const DepthProfile d = depth_profile(p, o);
  // Fibonacci sampling error: the 1e6 → 1e7 change is 1.3e-9, so the 1e7 estimate is within a few
  // 1e-9 of the truth; 1e-8 is that bound with margin.
  EXPECT_NEAR(e.solid_angle.z_mean, d.z_mean, 1e-8);
  // A sample median errs by the CDF's sampling error (~2e-5 at 1e7 rays, from the 1e6 → 1e7
  // histogram change) over the depth density at the median (~24 /R).
  EXPECT_NEAR(e.solid_angle.z_median, d.z_median, 2e-6);
  EXPECT_GE(e.z_max, d.z_max_sampled) << "the exact deepest point bounds every sample";
  double l1 = 0;
  for (std::size_t j = 0; j < e.solid_angle.p.size(); ++j) l1 += std::abs(e.solid_angle.p[j] - d.p[j]);
  EXPECT_LT(l1, 3e-4);  // band boundaries are curves: Fibonacci error ~M^-3/4 per band
  EXPECT_NEAR(e.solid_angle.iso.Sq, d.iso.Sq, 1e-8);
}

TEST(ExactStatistics, ErrorEstimateBoundsTheActualError) {
  const Particle p = generate_regular_particle({}).particle;
  ExactOptions loose, tight;
  loose.tol = 1e-6;
  tight.tol = 1e-13;
  const ExactProfile a = exact_profile(p, loose), b = exact_profile(p, tight);
  const double actual = std::abs(a.solid_angle.z_mean - b.solid_angle.z_mean);
  EXPECT_LE(actual, a.solid_angle.z_mean_error + 1e-15);
  EXPECT_LE(a.solid_angle.z_mean_error, loose.tol);
  EXPECT_LE(std::abs(a.surface.z_mean - b.surface.z_mean), a.surface.z_mean_error + 1e-15);
}

TEST(ExactStatistics, MassPropertiesAgreeWithMonteCarlo) {
  const Particle p = generate_regular_particle({}).particle;
  const MassProperties m = mass_properties(p);
  const RayCaster c(p);
  // Points uniform in the cube [−1, 1]³, inside the star-shaped solid iff |x| ≤ ρ(x̂).
  const std::size_t M = 400000;
  std::vector<Eigen::Vector3d> pts(M), dirs(M);
  for (std::size_t i = 0; i < M; ++i) {
    pts[i] = Eigen::Vector3d(2 * counter_uniform(9, 1, i) - 1, 2 * counter_uniform(9, 2, i) - 1, 2 * counter_uniform(9, 3, i) - 1);
    dirs[i] = pts[i].normalized();
  }
  std::vector<double> rho(M);
  c.cast(dirs, rho);
  // Estimators of V, ∫x dV and ∫(y² + z²) dV as means of f·1[inside]·8 with their standard errors.
  double s[5] = {0}, s2[5] = {0};
  for (std::size_t i = 0; i < M; ++i) {
    if (!(pts[i].norm() <= rho[i])) continue;
    const Eigen::Vector3d& x = pts[i];
    const double f[5] = {8.0, 8 * x.x(), 8 * x.z(), 8 * (x.y() * x.y() + x.z() * x.z()), 8 * x.x() * x.y()};
    for (int j = 0; j < 5; ++j) {
      s[j] += f[j];
      s2[j] += f[j] * f[j];
    }
  }
  const Eigen::Matrix3d I_O = m.inertia + m.volume * (m.centroid.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                      m.centroid * m.centroid.transpose());
  const double exact[5] = {m.volume, m.volume * m.centroid.x(), m.volume * m.centroid.z(), I_O(0, 0), -I_O(0, 1)};
  for (int j = 0; j < 5; ++j) {
    const double mean = s[j] / M, se = std::sqrt((s2[j] / M - mean * mean) / M);
    EXPECT_NEAR(exact[j], mean, 5 * se) << "estimator " << j;  // 5σ: chance failure < 1e-6
  }
}

// 300 balls of radius 0.998 within 1e-3 of O: every pair meets and almost every crease is hidden
// by several balls at once (the case the early clipping exists for). The exact mean depth agrees
// with 10⁶ random rays within 5 standard errors (σ/√n with the sampled σ, about 1e-7 here).
TEST(ExactStatistics, HeavilyOverlappingBallsMatchSampling) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Particle p;
  p.enveloping_radius = 1;
  while (p.spheres.size() < 300) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() <= 1) p.spheres.push_back({1e-3 * x, 0.998});
  }
  const ExactProfile e = exact_profile(p);
  ProfileOptions o;
  o.random = true;
  o.seed = 5;
  const DepthProfile d = depth_profile(p, o);
  EXPECT_NEAR(e.solid_angle.z_mean, d.z_mean, 5 * d.z_std / 1e3);
  EXPECT_GT(e.z_max, d.z_max_sampled - 1e-15);
}

// Tangencies and coincidences, each against its closed form: a ball internally tangent to the
// centred one is buried (the surface is the centred ball's: z = 0.1 everywhere); an exact
// duplicate changes nothing; a ball externally tangent to the one holding O exposes its
// silhouette, so the boundary is no radial graph and is reported as such.
TEST(ExactStatistics, TangentAndCoincidentSubspheresKeepTheirClosedForms) {
  const ExactProfile inner = exact_profile(make_particle({{0, 0, 0, 0.9}, {0.4, 0, 0, 0.5}}));
  EXPECT_NEAR(inner.solid_angle.z_mean, 0.1, 1e-15);
  EXPECT_NEAR(inner.z_max, 0.1, 1e-15);
  const ExactProfile one = exact_profile(make_particle({{0, 0.3, 0, 0.7}}));
  const ExactProfile two = exact_profile(make_particle({{0, 0.3, 0, 0.7}, {0, 0.3, 0, 0.7}}));
  EXPECT_NEAR(two.solid_angle.z_mean, one.solid_angle.z_mean, 1e-15);
  EXPECT_NEAR(two.z_max, one.z_max, 1e-15);
  const ParticleGeometry touching(make_particle({{0, 0, 0, 0.6}, {0.9, 0, 0, 0.3}}), "touching");
  EXPECT_FALSE(touching.radial_graph().radial_graph);
}
