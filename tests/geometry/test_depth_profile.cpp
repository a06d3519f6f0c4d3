// Depth statistics against closed forms (one off-centre ball), GSL quadrature, and convergence.
#include <gsl/gsl_sf_ellint.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>

#include "geometry/base/error.hpp"
#include "geometry/rays/deepest_point.hpp"
#include "geometry/statistics/depth_profile.hpp"
#include "geometry/model/regular_particle.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
constexpr double a = 0.3, r = 0.7;  // off-centre ball containing O, touching the envelope
const double k2 = r * r - a * a;

// ρ as a function of x = cos θ for the ball on the z axis.
double rho_of_x(double x) { return a * x + std::sqrt(k2 + a * a * x * x); }
// Inverse: the x where ρ = value (from ρ² − 2aρx + a² = r²).
double x_of_rho(double v) { return (v * v - k2) / (2 * a * v); }

}  // namespace

TEST(DepthProfile, CentredBallIsPerfectlySmooth) {
  ProfileOptions o;
  o.rays = 10000;
  const DepthProfile d = depth_profile(make_particle({{0, 0, 0, 1}}), o);
  EXPECT_EQ(d.z_mean, 0.0);
  EXPECT_EQ(d.z_max, 0.0);
  EXPECT_EQ(d.z_min, 0.0);
  EXPECT_EQ(d.holes, 0u);
  EXPECT_EQ(d.p[0], 1.0);
  EXPECT_EQ(d.iso.Sq, 0.0);
  EXPECT_TRUE(std::isnan(d.iso.Ssk)) << "skewness of a surface without relief is undefined";
}

TEST(DepthProfile, OffCentreBallSolidAngleMatchesClosedForm) {
  ProfileOptions o;
  o.rays = 1000000;
  o.bins = 20;
  const DepthProfile d = depth_profile(make_particle({{0, 0, a, r}}), o);
  const double k = std::sqrt(k2);
  const double mean_rho = r / 2 + k2 / (2 * a) * std::log((a + r) / k);
  // For a zonal integrand the Fibonacci z-coordinates are the midpoint rule in x = cos θ: error
  // O(1/M²) ~ 1e-12 for this smooth ρ(x); 1e-10 leaves room for summation rounding of 1e6 terms.
  EXPECT_NEAR(d.z_mean, 1 - mean_rho, 1e-10);
  EXPECT_NEAR(d.z_max, 1 - (r - a), 1e-15);  // exact deepest point, the antipode
  EXPECT_NEAR(d.z_min, 1 - (r + a), 1e-15);
  // Half the solid angle has x > 0: the median depth is at x = 0, ρ = k. The lattice's z are
  // equispaced by 2/M and z'(x) = a(1 + ...) < 1, so the sample median is within 2/M.
  EXPECT_NEAR(d.z_median, 1 - k, 2e-6);
  // Bands of depth are zones x ∈ [x(ρ_hi), x(ρ_lo)]: probability (Δx)/2 exactly. Fibonacci z are
  // equispaced, so each count is within 1 node of exact: |Δp| ≤ 2/M.
  for (std::size_t j = 0; j < d.p.size(); ++j) {
    const double x_top = std::clamp(x_of_rho(1 - d.edges[j]), -1.0, 1.0);
    const double x_bot = std::clamp(x_of_rho(1 - d.edges[j + 1]), -1.0, 1.0);
    EXPECT_NEAR(d.p[j], (x_top - x_bot) / 2, 2e-6) << "bin " << j;
  }
  // ISO 25178 moments against GSL quadrature of η = z_mean − z = ρ − ⟨ρ⟩.
  const double m = mean_rho;
  const double sa = test::half_integral([&](double x) { return std::abs(rho_of_x(x) - m); });
  const double s2 = test::half_integral([&](double x) { return std::pow(rho_of_x(x) - m, 2); });
  const double s3 = test::half_integral([&](double x) { return std::pow(rho_of_x(x) - m, 3); });
  const double s4 = test::half_integral([&](double x) { return std::pow(rho_of_x(x) - m, 4); });
  // Midpoint rule again (|η| has one kink, still O(1/M²)); the ratios Ssk, Sku divide by Sq³, Sq⁴
  // ~1e-3…1e-4, amplifying absolute errors ~1e4×.
  EXPECT_NEAR(d.iso.Sa, sa, 1e-10);
  EXPECT_NEAR(d.iso.Sq, std::sqrt(s2), 1e-10);
  EXPECT_NEAR(d.iso.Ssk, s3 / std::pow(s2, 1.5), 1e-7);
  EXPECT_NEAR(d.iso.Sku, s4 / (s2 * s2), 1e-7);
  EXPECT_NEAR(d.iso.Sz, 2 * a, 1e-15);
}

TEST(DepthProfile, OffCentreBallPaperAnglesMatchEllipticIntegral) {
  // With φ uniform on [0, π]: ⟨ρ⟩ = (1/π)∫₀^π √(r² − a² sin²φ) dφ = (2/π) r E(a/r).
  ProfileOptions o;
  o.rays = 1000000;
  o.measure = Measure::PaperAngles;
  const DepthProfile d = depth_profile(make_particle({{0, 0, a, r}}), o);
  const double mean_rho = 2 / std::numbers::pi * r * gsl_sf_ellint_Ecomp(a / r, GSL_PREC_DOUBLE);
  // Midpoint rule in φ with M nodes on a smooth periodic integrand: error far below 1e-9.
  EXPECT_NEAR(d.z_mean, 1 - mean_rho, 1e-9);
}

TEST(DepthProfile, MonteCarloWithinItsStandardError) {
  const Particle p = make_particle({{0, 0, a, r}});
  const double k = std::sqrt(k2);
  const double exact = 1 - (r / 2 + k2 / (2 * a) * std::log((a + r) / k));
  for (std::uint64_t seed : {1, 2, 3}) {
    ProfileOptions o;
    o.rays = 200000;
    o.random = true;
    o.seed = seed;
    const DepthProfile d = depth_profile(p, o);
    // 5 standard errors: fails by chance with probability < 1e-6 per seed.
    EXPECT_NEAR(d.z_mean, exact, 5 * d.z_std / std::sqrt(double(o.rays))) << seed;
  }
}

TEST(DepthProfile, HoleFractionOfAConeShadow) {
  // Ball at distance 0.7, radius 0.3, not containing O: the rays meeting it fill a cone of half
  // angle asin(3/7); the rest, 1 − (1 − cos)/2 of the sphere, are holes.
  ProfileOptions o;
  o.rays = 1000000;
  const DepthProfile d = depth_profile(make_particle({{0, 0, 0.7, 0.3}}), o);
  const double cone = (1 - std::sqrt(1 - 9.0 / 49.0)) / 2;
  EXPECT_NEAR(d.hole_fraction, 1 - cone, 2e-6);  // zonal region: within 2 nodes of 1/M each
  EXPECT_EQ(d.rays, o.rays);
}

TEST(DepthProfile, ReferenceAgreesBetweenOneAndTenMillionRays) {
  const Particle p = generate_regular_particle({}).particle;
  const RayCaster c(p);
  ProfileOptions o6, o7;
  o6.rays = 1000000;
  o7.rays = 10000000;
  const DepthProfile d6 = depth_profile(c, o6), d7 = depth_profile(c, o7);
  // The bar: z_mean, z_max and the histogram agree to 2e-4 (R, R and probability).
  EXPECT_LE(std::abs(d6.z_mean - d7.z_mean), 2e-4);
  EXPECT_LE(std::abs(d6.z_max - d7.z_max), 2e-4);
  // The geometric deepest point found with 1e6 rays must bound every one of the 1e7 samples.
  EXPECT_GE(d6.z_max, d7.z_max_sampled);
  ASSERT_EQ(d6.p.size(), d7.p.size());
  for (std::size_t j = 0; j < d6.p.size(); ++j) EXPECT_LE(std::abs(d6.p[j] - d7.p[j]), 2e-4) << j;
  RecordProperty("dz_mean", std::to_string(std::abs(d6.z_mean - d7.z_mean)));
}

TEST(DepthProfile, OverhangingClumpKeepsTheSampledMaximum) {
  // Regression: on this clump some subsphere silhouettes are exposed (not a radial graph) and the
  // geometric candidates alone stayed ~0.007 R below the sampled maximum; z_max must never be
  // below a depth that was actually sampled.
  Particle p = test::random_particle(2, 30, 0.2, 0.5);
  p.spheres.push_back({Eigen::Vector3d::Zero(), 0.3});
  ProfileOptions o;
  o.rays = 200000;
  const DepthProfile d = depth_profile(p, o);
  ASSERT_GT(d.z_max_sampled, deepest_point(RayCaster(p)).z) << "still an overhang case";
  EXPECT_EQ(d.z_max, d.z_max_sampled) << "the sampled maximum is kept, not the lower candidate";
}

TEST(DepthProfile, ResultIndependentOfThreadCount) {
  const Particle p = test::random_particle(5, 200, 0.05, 0.4);
  ProfileOptions o;
  o.rays = 300000;
  o.random = true;
  o.seed = 7;
  DepthProfile d1, d2;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    d1 = depth_profile(p, o);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    d2 = depth_profile(p, o);
  }
  EXPECT_EQ(d1.z_mean, d2.z_mean);
  EXPECT_EQ(d1.z_median, d2.z_median);
  EXPECT_EQ(d1.p, d2.p);
  EXPECT_EQ(d1.iso.Sku, d2.iso.Sku);
}

TEST(DepthProfile, BadOptionsAreRejected) {
  const Particle p = make_particle({{0, 0, 0, 1}});
  ProfileOptions o;
  o.rays = 0;
  EXPECT_THROW(depth_profile(p, o), qsphere::InputError);
  o = {};
  o.bins = 0;
  EXPECT_THROW(depth_profile(p, o), qsphere::InputError);
  o = {};
  o.range = std::make_pair(0.1, 0.05);
  EXPECT_THROW(depth_profile(p, o), qsphere::InputError);
}
