// Exact radial distance: analytic cases, Embree vs brute force on hard rays, and properties.
// Normalised units (R = 1) unless a test says otherwise.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "geometry/rays/radial_depth.hpp"
#include "geometry/model/regular_particle.hpp"
#include "test_support.hpp"

using namespace qsphere;
using qsphere::test::make_particle;
using qsphere::test::random_direction;
using qsphere::test::random_particle;

namespace {

// The caster must reproduce the brute force exactly: both evaluate the same kernel in double, so
// any difference means a candidate was missed or a tie broken differently. The bar is
// 1e-12 R; we assert bit equality, which is stronger, and report the difference if it fails.
void expect_same_as_brute_force(const RayCaster& c, const Eigen::Vector3d& u) {
  const auto e = c.cast(u);
  const auto b = radial_distance_brute_force(c.particle(), u);
  ASSERT_EQ(e.has_value(), b.has_value()) << "hole disagreement at u = " << u.transpose();
  if (!e) return;
  EXPECT_EQ(e->rho, b->rho) << "u = " << u.transpose() << " diff " << e->rho - b->rho;
  EXPECT_EQ(e->sphere, b->sphere) << "u = " << u.transpose();
}

}  // namespace

TEST(RadialDepth, CentredBallHasZeroDepthEverywhere) {
  const Particle p = make_particle({{0, 0, 0, 1}});
  const RayCaster c(p);
  for (std::uint64_t i = 0; i < 10000; ++i) {
    const auto h = c.cast(random_direction(1, i));
    ASSERT_TRUE(h);
    // b = 0 and w = 0 exactly, so ρ = √1 = 1 with no rounding at all.
    EXPECT_EQ(h->rho, 1.0);
  }
}

TEST(RadialDepth, OffCentreBallMatchesClosedForm) {
  const double a = 0.3, r = 0.7;  // contains O, touches the envelope at +z
  const RayCaster c(make_particle({{0, 0, a, r}}));
  for (std::uint64_t i = 0; i < 20000; ++i) {
    const Eigen::Vector3d u = random_direction(2, i);
    // Law of cosines ρ² − 2aρ cosθ + a² = r² solved in long double: an independent route.
    const long double ct = u.z();
    const long double ref = a * ct + std::sqrt((long double)a * a * ct * ct - (long double)a * a + (long double)r * r);
    const auto h = c.cast(u);
    ASSERT_TRUE(h);
    // ρ ≈ 0.4…1: a few ulps of double (2.2e-16) from each side; 1e-15 leaves room for 4 ulps.
    EXPECT_NEAR(h->rho, (double)ref, 1e-15);
  }
}

TEST(RadialDepth, BallNotContainingOriginLeavesHolesOutsideItsCone) {
  const double a = 0.7, r = 0.3;
  const RayCaster c(make_particle({{0, 0, a, r}}));
  const double cos_cone = std::sqrt(1.0 - (r / a) * (r / a));
  int holes = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    const Eigen::Vector3d u = random_direction(3, i);
    const auto h = c.cast(u);
    if (std::abs(u.z() - cos_cone) < 1e-9) continue;  // the rim itself is the grazing test's job
    EXPECT_EQ(h.has_value(), u.z() > cos_cone) << u.transpose();
    holes += !h;
  }
  EXPECT_GT(holes, 0);
  const auto v = radial_distance(make_particle({{0, 0, a, r}}), std::vector<Eigen::Vector3d>{{0, 0, -1}});
  EXPECT_TRUE(std::isnan(v[0])) << "a hole is NaN in batched output, never 0";
}

TEST(RadialDepth, TwoEqualBallsCreaseInClosedForm) {
  // Centres d(cos α, ±sin α, 0), equal radii: the crease lies in the plane y = 0 on the circle of
  // centre (d cos α, 0, 0) and radius h = √(r² − d² sin² α).
  const double d = 0.75, alpha = 0.2, r = 0.25;
  const Particle p = make_particle({{d * std::cos(alpha), d * std::sin(alpha), 0, r},
                                    {d * std::cos(alpha), -d * std::sin(alpha), 0, r}});
  const RayCaster c(p);
  const double h = std::sqrt(r * r - d * d * std::sin(alpha) * std::sin(alpha));
  const double m = d * std::cos(alpha);
  for (double gamma : {0.0, 0.3, 0.8, 1.2, std::numbers::pi / 2}) {
    const Eigen::Vector3d pt(m + h * std::cos(gamma), 0.0, h * std::sin(gamma));
    const Eigen::Vector3d u = pt.normalized();
    const auto hit = c.cast(u);
    ASSERT_TRUE(hit);
    // On the crease both balls give |p|; |p| itself carries ~2 ulps of rounding.
    EXPECT_NEAR(hit->rho, pt.norm(), 1e-15);
    EXPECT_EQ(hit->sphere, 0u) << "an exact tie goes to the lower index";
    expect_same_as_brute_force(c, u);
    // Just off the crease the ball on that side owns the ray, and ρ is continuous.
    for (double eps : {1e-6, 1e-9, 1e-12}) {
      const Eigen::Vector3d up = (u + Eigen::Vector3d(0, eps, 0)).normalized();
      const Eigen::Vector3d dn = (u - Eigen::Vector3d(0, eps, 0)).normalized();
      ASSERT_TRUE(c.cast(up) && c.cast(dn));
      EXPECT_EQ(c.cast(up)->sphere, 0u);
      EXPECT_EQ(c.cast(dn)->sphere, 1u);
      // ρ is continuous across the crease with slope |dρ/dθ| = ρ·tan(normal, ray) ≈ 2.15 at
      // most on this circle: |Δρ| ≤ 3·eps.
      EXPECT_NEAR(c.cast(up)->rho, hit->rho, 3 * eps);
      EXPECT_NEAR(c.cast(dn)->rho, hit->rho, 3 * eps);
      expect_same_as_brute_force(c, up);
      expect_same_as_brute_force(c, dn);
    }
  }
}

TEST(RadialDepth, GrazingRaysMatchBruteForce) {
  // Rays exactly on (and a few ulps either side of) the tangent cone of every subsphere.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Particle p = random_particle(seed, 60, 0.02, 0.4);
    const RayCaster c(p);
    for (std::size_t k = 0; k < p.spheres.size(); ++k) {
      const Eigen::Vector3d X = p.spheres[k].centre;
      const double dist = X.norm();
      if (dist <= p.spheres[k].radius) continue;  // contains O: no tangent rays
      const double s = p.spheres[k].radius / dist, co = std::sqrt(1 - s * s);
      const Eigen::Vector3d e1 = X / dist, e2 = e1.unitOrthogonal(), e3 = e1.cross(e2);
      for (int j = 0; j < 8; ++j) {
        const double az = 2 * std::numbers::pi * j / 8;
        const Eigen::Vector3d t = std::cos(az) * e2 + std::sin(az) * e3;
        for (double wiggle : {-1e-9, -1e-15, 0.0, 1e-15, 1e-9})
          expect_same_as_brute_force(c, (co * e1 + (s + wiggle) * t).normalized());
      }
    }
  }
}

TEST(RadialDepth, GrazingRayOfTangentBallReachesTangentPoint) {
  // Ray tangent to a ball not containing O: ρ → √(a² − r²) at the rim.
  const double a = 0.6, r = 0.3;
  const RayCaster c(make_particle({{a, 0, 0, r}}));
  const double alpha = std::asin(r / a);
  const double inside = alpha - 1e-12;
  const auto h = c.cast({std::cos(inside), std::sin(inside), 0});
  ASSERT_TRUE(h);
  // Near tangency ρ(θ) − ρ_t ≈ √(2 a r cos α · Δθ)…: ≈ 1e-6 for Δθ = 1e-12.
  EXPECT_NEAR(h->rho, std::sqrt(a * a - r * r), 2e-6);
  EXPECT_FALSE(c.cast({std::cos(alpha + 1e-12), std::sin(alpha + 1e-12), 0}));
}

TEST(RadialDepth, CreaseRaysMatchBruteForce) {
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    const Particle p = random_particle(seed, 80, 0.05, 0.35);
    const RayCaster c(p);
    const auto& s = p.spheres;
    int tested = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j) {
        const Eigen::Vector3d ab = s[j].centre - s[i].centre;
        const double d = ab.norm();
        if (!(d < s[i].radius + s[j].radius && d > std::abs(s[i].radius - s[j].radius))) continue;
        const Eigen::Vector3d e = ab / d, e2 = e.unitOrthogonal(), e3 = e.cross(e2);
        const double t = (d * d + s[i].radius * s[i].radius - s[j].radius * s[j].radius) / (2 * d);
        const double h = std::sqrt(s[i].radius * s[i].radius - t * t);
        for (int q = 0; q < 6; ++q) {
          const double az = 2 * std::numbers::pi * q / 6;
          const Eigen::Vector3d pt = s[i].centre + t * e + h * (std::cos(az) * e2 + std::sin(az) * e3);
          if (pt.norm() > 0) expect_same_as_brute_force(c, pt.normalized());
          ++tested;
        }
      }
    EXPECT_GT(tested, 100);
  }
}

TEST(RadialDepth, NearlyCoincidentSpheresResolvedInDoublePrecision) {
  // Centres and radii differing by 1e-10…1e-13 R: float (7 digits) cannot tell these apart, so a
  // float decision would pick the wrong owner; the double decision must match brute force.
  Particle p;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d n = fibonacci_node(k / 4, 10);
    const double tiny = std::pow(10.0, -10 - (k % 4));
    p.spheres.push_back({0.8 * n + tiny * Eigen::Vector3d(1, -1, 0.5), 0.2 - tiny});
  }
  const RayCaster c(p);
  for (std::uint64_t i = 0; i < 20000; ++i) expect_same_as_brute_force(c, random_direction(4, i));
}

TEST(RadialDepth, DuplicateSpheresTieToLowestIndex) {
  const Particle p = make_particle({{0.5, 0, 0, 0.4}, {0, 0.5, 0, 0.4}, {0.5, 0, 0, 0.4}, {0.5, 0, 0, 0.4}});
  const RayCaster c(p);
  const auto h = c.cast({1, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->sphere, 0u);
  EXPECT_NEAR(h->rho, 0.9, 2e-16);  // b = 0.5, w = 0: ρ = 0.5 + √(0.4²) within an ulp or two
  for (std::uint64_t i = 0; i < 5000; ++i) expect_same_as_brute_force(c, random_direction(5, i));
}

TEST(RadialDepth, ConcentricSpheresOnlyTheLargestCounts) {
  const Particle p = make_particle({{0, 0, 0.2, 0.3}, {0, 0, 0.2, 0.7}, {0, 0, 0.2, 0.5}, {0, 0, 0.2, 0.7 - 1e-13}});
  const RayCaster c(p);
  const RayCaster largest(make_particle({{0, 0, 0.2, 0.7}}));
  for (std::uint64_t i = 0; i < 5000; ++i) {
    const Eigen::Vector3d u = random_direction(6, i);
    ASSERT_TRUE(c.cast(u));
    EXPECT_EQ(c.cast(u)->sphere, 1u);
    EXPECT_EQ(c.cast(u)->rho, largest.cast(u)->rho);
    expect_same_as_brute_force(c, u);
  }
}

TEST(RadialDepth, TinySubsphereKeepsFullRelativeAccuracy) {
  const double a = 0.9, r = 1e-9;
  const Particle p = make_particle({{0, 0, 0, 0.5}, {0, 0, a, r}});
  const RayCaster c(p);
  for (double frac : {0.0, 0.3, 0.9, 0.999}) {
    const double delta = frac * r / a;  // inside the tiny sphere's cone
    const Eigen::Vector3d u(std::sin(delta), 0.0, std::cos(delta));
    // Reference in long double from δ directly: a cosδ + √(r² − a² sin²δ), no cancellation.
    const long double ld = (long double)a * std::cos((long double)delta) +
                           std::sqrt((long double)r * r - std::pow((long double)a * std::sin((long double)delta), 2));
    const auto h = c.cast(u);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->sphere, 1u);
    // ρ ≈ 0.9: a couple of ulps (1.1e-16) absolute; the chord √(r² − d²) ~ 1e-9 is resolved to
    // ~1e-16 relative of ρ, far below the 1e-12 bar, where b² − |X|² + r² would lose it entirely.
    EXPECT_NEAR(h->rho, (double)ld, 3e-16);
    expect_same_as_brute_force(c, u);
  }
  // The tiny sphere alone: everything but its ~1e-18 sr cone is a hole.
  const RayCaster alone(make_particle({{0, 0, a, r}}));
  EXPECT_TRUE(alone.cast({0, 0, 1}));
  EXPECT_FALSE(alone.cast(Eigen::Vector3d(1e-8, 0, 1).normalized()));
}

TEST(RadialDepth, HugeAndTinyParticleScalesMatchBruteForce) {
  const Particle base = random_particle(21, 100, 0.05, 0.3);
  for (double scale : {1e-6, 1.0, 1e6}) {
    Particle p = base;
    p.enveloping_radius = scale;
    for (auto& s : p.spheres) {
      s.centre *= scale;
      s.radius *= scale;
    }
    const RayCaster c(p), c1(base);
    for (std::uint64_t i = 0; i < 3000; ++i) {
      const Eigen::Vector3d u = random_direction(22, i);
      expect_same_as_brute_force(c, u);
      const auto h = c.cast(u), h1 = c1.cast(u);
      ASSERT_EQ(h.has_value(), h1.has_value());
      // Scaling by a power of ten is not exact in binary: the inputs and the kernel's ~10
      // operations each round, so allow ~50 ulps of ρ ≤ 1.
      if (h) {
        EXPECT_NEAR(h->rho / scale, h1->rho, 1e-14);
      }
    }
  }
}

TEST(RadialDepth, RandomParticlesMatchBruteForce) {
  for (std::uint64_t seed = 31; seed <= 50; ++seed) {
    const std::size_t n = 1 + counter_bits(seed, 0, 0) % 400;
    const Particle p = random_particle(seed, n, 1e-3, 0.9);
    const RayCaster c(p);
    for (std::uint64_t i = 0; i < 3000; ++i) expect_same_as_brute_force(c, random_direction(seed, i));
  }
}

TEST(RadialDepth, HundredThousandSubspheresMatchBruteForceOnSample) {
  RegularParticleOptions o;
  o.n = 100000;
  o.radius = 0.2 * std::sqrt(300.0 / 1e5);
  o.depth = o.radius / 4;
  const Particle p = generate_regular_particle(o).particle;
  const RayCaster c(p);
  std::vector<Eigen::Vector3d> dirs;
  for (std::uint64_t i = 0; i < 1500; ++i) dirs.push_back(random_direction(7, i));
  std::vector<double> rho(dirs.size());
  c.cast(dirs, rho);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const auto b = radial_distance_brute_force(p, dirs[i]);
    ASSERT_TRUE(b);
    EXPECT_LE(std::abs(rho[i] - b->rho), 1e-12);
    EXPECT_EQ(rho[i], b->rho);
  }
}

TEST(RadialDepth, BatchedCastWithWarmStartMatchesBruteForce) {
  // The batched path seeds each ray with its predecessor's owner: check every ray and owner,
  // including duplicated subspheres whose ties must still go to the lowest index.
  for (std::uint64_t seed = 71; seed <= 74; ++seed) {
    Particle p = random_particle(seed, 150, 0.03, 0.4);
    for (std::size_t k = 0; k < 150; k += 7) p.spheres.push_back(p.spheres[k]);
    const RayCaster c(p);
    const DirectionSampler s{50000, Measure::SolidAngle, seed % 2 == 0, seed};
    std::vector<double> rho(s.count);
    std::vector<std::uint32_t> owner(s.count);
    c.cast(s, 0, rho, owner);
    for (std::size_t i = 0; i < s.count; ++i) {
      const auto b = radial_distance_brute_force(p, s(i));
      ASSERT_EQ(b.has_value(), !std::isnan(rho[i])) << i;
      if (!b) continue;
      ASSERT_EQ(rho[i], b->rho) << i;
      ASSERT_EQ(owner[i], b->sphere) << i;
    }
  }
}

TEST(RadialDepth, BatchedOutputIndependentOfThreadCount) {
  const Particle p = random_particle(61, 300, 0.05, 0.3);
  const RayCaster c(p);
  const DirectionSampler s{200000, Measure::SolidAngle, true, 9};
  std::vector<double> r1(s.count), r2(s.count);
  std::vector<std::uint32_t> o1(s.count), o2(s.count);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    c.cast(s, 0, r1, o1);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    c.cast(s, 0, r2, o2);
  }
  EXPECT_EQ(0, std::memcmp(r1.data(), r2.data(), r1.size() * sizeof(double)));
  EXPECT_EQ(o1, o2);
  for (std::size_t i = 0; i < s.count; i += 997) {
    const auto b = radial_distance_brute_force(p, s(i));
    ASSERT_TRUE(b.has_value() == !std::isnan(r1[i]));
    if (b) {
      EXPECT_EQ(r1[i], b->rho);
    }
  }
}
