// Mass properties of the union of balls for any clump (union_surface, union_mass_properties):
// closed forms by inclusion–exclusion of balls and spherical caps (one ball, two balls, a chain,
// nested, internally tangent and coincident balls), Monte Carlo for clumps with triple overlaps
// and several pieces, and the reference particle, whose core is a cavity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/union/union_faces.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;
using test::with_envelope;

namespace {

constexpr double kPi = std::numbers::pi;

// Volume, first and second moments about the origin (∫1, ∫x, ∫x xᵀ over the region).
struct Moments {
  double V = 0;
  Eigen::Vector3d M1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Moments& operator+=(const Moments& o) {
    V += o.V, M1 += o.M1, S += o.S;
    return *this;
  }
  Moments& operator-=(const Moments& o) {
    V -= o.V, M1 -= o.M1, S -= o.S;
    return *this;
  }
};

Moments ball(const Eigen::Vector3d& c, double r) {
  Moments m;
  m.V = 4.0 / 3.0 * kPi * r * r * r;
  m.M1 = m.V * c;
  m.S = m.V * c * c.transpose() + m.V * r * r / 5.0 * Eigen::Matrix3d::Identity();
  return m;
}

// The cap {x : (x − c)·u ≥ a} of the ball (c, r), |a| ≤ r, from the polynomial antiderivatives of
// its slices (radius² = r² − z²): ∫dV, ∫z dV, ∫z² dV, ∫(x² + y²) dV.
Moments cap(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& u, double a) {
  const auto F = [&](double z, int k) {
    const double r2 = r * r;
    switch (k) {
      case 0: return kPi * (r2 * z - z * z * z / 3);
      case 1: return kPi * (r2 * z * z / 2 - std::pow(z, 4) / 4);
      case 2: return kPi * (r2 * z * z * z / 3 - std::pow(z, 5) / 5);
      default: return kPi / 2 * (r2 * r2 * z - 2 * r2 * z * z * z / 3 + std::pow(z, 5) / 5);
    }
  };
  const double V = F(r, 0) - F(a, 0), Z1 = F(r, 1) - F(a, 1), Z2 = F(r, 2) - F(a, 2), T = F(r, 3) - F(a, 3);
  const Eigen::Matrix3d uu = u * u.transpose();
  const Eigen::Matrix3d S_c = T / 2 * (Eigen::Matrix3d::Identity() - uu) + Z2 * uu;  // about c
  const Eigen::Vector3d m1_c = Z1 * u;
  Moments m;
  m.V = V;
  m.M1 = V * c + m1_c;
  m.S = S_c + c * m1_c.transpose() + m1_c * c.transpose() + V * c * c.transpose();
  return m;
}

// The lens of two overlapping balls, neither inside the other: the two caps beyond their radical plane.
Moments lens(const Sphere& a, const Sphere& b) {
  const Eigen::Vector3d f = b.centre - a.centre;
  const double d = f.norm();
  const Eigen::Vector3d u = f / d;
  const double da = (d * d + a.radius * a.radius - b.radius * b.radius) / (2 * d);
  Moments m = cap(a.centre, a.radius, u, da);
  m += cap(b.centre, b.radius, -u, d - da);
  return m;
}

// Asserts that the union's properties are the moments' to `rel` (relative to the volume and
// R-scaled moments of the clump).
void expect_matches(const MassProperties& got, const Moments& want, double R, double rel) {
  const Eigen::Vector3d c = want.M1 / want.V;
  const Eigen::Matrix3d S_c = want.S - want.V * c * c.transpose();
  const Eigen::Matrix3d I = S_c.trace() * Eigen::Matrix3d::Identity() - S_c;
  EXPECT_NEAR(got.volume, want.V, rel * want.V);
  EXPECT_LE((got.centroid - c).norm(), rel * R);
  EXPECT_LE((got.inertia - I).norm(), rel * want.V * R * R);
}

}  // namespace

// The bar: 1e-12 relative. The integrals converge to 1e-12 (R-normalised, the budget
// shared by all arcs) and the closed forms round to ~1e-15, far below any geometric error (a
// missed or doubled arc changes the volume by > 1e-4).
constexpr double kClosedForm = 1e-12;

TEST(UnionMass, OneBallIsTheBall) {
  const Particle p = make_particle({{0.1, -0.2, 0.05, 0.6}});
  const MassProperties u = union_mass_properties(p);
  expect_matches(u, ball({0.1, -0.2, 0.05}, 0.6), 1, kClosedForm);
  EXPECT_NEAR(u.area, 4 * kPi * 0.36, 1e-11);
}

TEST(UnionMass, TwoBallsAreBothBallsLessTheirLens) {
  // Far from O and off every axis: no radial-graph assumption can hold for such a pair.
  const Particle p = make_particle({{0.5, 0.3, -0.1, 0.35}, {0.1, 0.6, 0.2, 0.25}});
  Moments want = ball(p.spheres[0].centre, 0.35);
  want += ball(p.spheres[1].centre, 0.25);
  want -= lens(p.spheres[0], p.spheres[1]);
  const MassProperties u = union_mass_properties(p);
  expect_matches(u, want, 1, kClosedForm);
}

TEST(UnionMass, ChainOfFiveBallsByInclusionExclusion) {
  // Neighbours overlap, next-but-one do not: the union is Σ balls − Σ lenses, exactly.
  Particle p;
  for (int i = 0; i < 5; ++i)
    p.spheres.push_back({Eigen::Vector3d(-0.8 + 0.4 * i, 0.05 * i * i - 0.2, 0.03 * i), 0.25 + 0.02 * i});
  p = with_envelope(p);
  Moments want;
  for (const auto& s : p.spheres) want += ball(s.centre, s.radius);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 2; j < 5; ++j)
      ASSERT_GT((p.spheres[j].centre - p.spheres[i].centre).norm(), p.spheres[i].radius + p.spheres[j].radius);
  for (int i = 0; i + 1 < 5; ++i) want -= lens(p.spheres[i], p.spheres[i + 1]);
  const MassProperties u = union_mass_properties(p);
  expect_matches(u, want, p.enveloping_radius, kClosedForm);
}

namespace {
// The union of balls centred on one line (the x axis through `origin`, along `axis`): each
// cross-section is a union of concentric disks, the largest, of radius² max_k (r_k² − (x − c_k)²).
// The f_k differ by linear functions, so the pieces where one is largest end where two are
// equal: between those breakpoints ρ² is one quadratic, the moments' integrands polynomials of
// degree ≤ 6 (πρ², xπρ², x²πρ², πρ⁴/4 per transverse axis), which 5-point Gauss–Legendre
// integrates exactly; the result is exact to rounding, however many balls overlap at once.
Moments collinear_union(const std::vector<std::pair<double, double>>& balls, const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& axis) {
  std::vector<double> cuts;
  for (const auto& [c, r] : balls) cuts.insert(cuts.end(), {c - r, c + r});
  for (std::size_t i = 0; i < balls.size(); ++i)
    for (std::size_t j = i + 1; j < balls.size(); ++j) {
      // r_i² − (x − c_i)² = r_j² − (x − c_j)²  ⇔  2x(c_i − c_j) = r_j² − r_i² + c_i² − c_j²
      const auto [ci, ri] = balls[i];
      const auto [cj, rj] = balls[j];
      if (ci != cj) cuts.push_back((rj * rj - ri * ri + ci * ci - cj * cj) / (2 * (ci - cj)));
    }
  std::sort(cuts.begin(), cuts.end());
  const double lo = cuts.front(), hi = cuts.back();
  static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
  double V = 0, X1 = 0, X2 = 0, T = 0;  // ∫πρ², ∫xπρ², ∫x²πρ², ∫πρ⁴/4
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
    const double a = std::clamp(cuts[q], lo, hi), b = std::clamp(cuts[q + 1], lo, hi);
    if (!(b > a)) continue;
    // The ball that is largest on this piece (at its midpoint): one quadratic all along it.
    const double mid = 0.5 * (a + b);
    double best = -INFINITY, bc = 0, br = 0;
    for (const auto& [c, r] : balls)
      if (r * r - (mid - c) * (mid - c) > best) best = r * r - (mid - c) * (mid - c), bc = c, br = r;
    if (best <= 0) continue;  // a gap between pieces
    for (int i = 0; i < 5; ++i) {
      const double x = mid + 0.5 * (b - a) * gx[i], w = 0.5 * (b - a) * gw[i];
      const double rho2 = br * br - (x - bc) * (x - bc);
      V += w * kPi * rho2;
      X1 += w * kPi * rho2 * x;
      X2 += w * kPi * rho2 * x * x;
      T += w * kPi * rho2 * rho2 / 4;
    }
  }
  // In the frame (axis, u, v): S = diag(X2, T, T); rotated to the world and shifted to `origin`.
  const Eigen::Vector3d e = axis.normalized(), u = e.unitOrthogonal(), v = e.cross(u);
  Eigen::Matrix3d S = X2 * e * e.transpose() + T * (u * u.transpose() + v * v.transpose());
  Moments m;
  m.V = V;
  const Eigen::Vector3d M1_local = X1 * e;
  m.M1 = M1_local + V * origin;
  m.S = S + M1_local * origin.transpose() + origin * M1_local.transpose() + V * origin * origin.transpose();
  return m;
}
}  // namespace

TEST(UnionMass, BallsOnALineWithATripleOverlapByTheirCrossSections) {
  // Three balls whose first and third overlap too (a triple overlap), and seven with up to four
  // overlapping at once, on a tilted line off O: the cross-section closed form (a collinear
  // clump is also the power diagram's degenerate, one-dimensional case).
  const Eigen::Vector3d origin(0.1, -0.2, 0.15), axis(1, 0.3, -0.4);
  for (const std::vector<std::pair<double, double>>& balls :
       {std::vector<std::pair<double, double>>{{-0.4, 0.45}, {0.0, 0.4}, {0.35, 0.35}},
        std::vector<std::pair<double, double>>{{-0.6, 0.3}, {-0.4, 0.25}, {-0.2, 0.3}, {0.0, 0.35}, {0.1, 0.2}, {0.3, 0.3}, {0.5, 0.25}}}) {
    Particle p;
    for (const auto& [c, r] : balls) p.spheres.push_back({origin + c * axis.normalized(), r});
    p = with_envelope(p);
    ASSERT_LT((p.spheres[2].centre - p.spheres[0].centre).norm(), p.spheres[0].radius + p.spheres[2].radius);
    expect_matches(union_mass_properties(p), collinear_union(balls, origin, axis), p.enveloping_radius, kClosedForm);
  }
}

TEST(UnionMass, NestedTangentAndCoincidentBallsAddNothing) {
  const Eigen::Vector3d c(0.1, 0.1, -0.1);
  for (const Particle& p : {make_particle({{0.1, 0.1, -0.1, 0.8}, {0.2, 0.0, -0.1, 0.3}}),          // nested
                            make_particle({{0.1, 0.1, -0.1, 0.8}, {0.6, 0.1, -0.1, 0.3}}),          // internally tangent
                            make_particle({{0.1, 0.1, -0.1, 0.8}, {0.1, 0.1, -0.1, 0.8}})}) {       // coincident
    const MassProperties u = union_mass_properties(p);
    expect_matches(u, ball(c, 0.8), 1, kClosedForm);
  }
}

TEST(UnionMass, EqualsTheSolidWhereTheBallsEncloseNoCavity) {
  // 40 balls of 0.6 R that all contain O: the union is the solid, computed over another
  // arrangement (the radial outer surface) with another meridian rule (Gauss–Legendre pieces
  // against the union's closed forms). Both converge to 1e-12: 1e-11 is their agreement.
  RegularParticleOptions o;
  o.n = 40;
  o.radius = 0.6;
  const Particle p = generate_regular_particle(o).particle;
  const MassProperties u = union_mass_properties(p), solid = mass_properties(p);
  EXPECT_NEAR(u.volume, solid.volume, 1e-11 * solid.volume);
  EXPECT_NEAR(u.area, solid.area, 1e-11 * solid.area);
  EXPECT_LE((u.centroid - solid.centroid).norm(), 1e-11);
  EXPECT_LE((u.inertia - solid.inertia).norm(), 1e-11 * solid.inertia.norm());
}

// Monte Carlo with `points` uniform points in the bounding box (volume B): each point gives
// Y = B·1_in·(1, x, y, z, |x|²), whose means are V, the first moment and ∫|x|² dV; the exact
// values must lie within 3 standard errors (estimated from the same samples) of them.
void expect_within_monte_carlo(const Particle& p, const MassProperties& m, std::uint64_t points) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& s : p.spheres) {
    lo = lo.cwiseMin(s.centre - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.centre + Eigen::Vector3d::Constant(s.radius));
  }
  const double B = (hi - lo).prod();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  std::array<double, 5> sum{}, sum2{};
  for (std::uint64_t i = 0; i < points; ++i) {
    const Eigen::Vector3d x = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(U(rng), U(rng), U(rng)));
    bool in = false;
    for (const auto& s : p.spheres)
      if ((x - s.centre).squaredNorm() <= s.radius * s.radius) {
        in = true;
        break;
      }
    if (!in) continue;
    const std::array<double, 5> y{B, B * x.x(), B * x.y(), B * x.z(), B * x.squaredNorm()};
    for (int k = 0; k < 5; ++k) sum[k] += y[k], sum2[k] += y[k] * y[k];
  }
  const std::array<double, 5> exact{m.volume, m.volume * m.centroid.x(), m.volume * m.centroid.y(),
                                    m.volume * m.centroid.z(),
                                    m.volume * m.centroid.squaredNorm() + m.inertia.trace() / 2};
  for (int k = 0; k < 5; ++k) {
    const double mean = sum[k] / double(points), var = sum2[k] / double(points) - mean * mean;
    EXPECT_NEAR(exact[k], mean, 3 * std::sqrt(var / double(points))) << "moment " << k;
  }
}

TEST(UnionMass, ClumpsWithTripleOverlapsAgreeWithMonteCarlo) {
  // A tetrahedral cluster of 4 (every triple overlaps), and random clumps of 10 and 60 balls
  // of mixed radii (cavities possible, several components where they fall apart).
  std::vector<Particle> clumps;
  {
    Particle t;
    const double s = 0.35;
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, 1, -1),
                                     Eigen::Vector3d(-1, -1, 1)})
      t.spheres.push_back({s * v / std::sqrt(3.0), 0.45});
    clumps.push_back(with_envelope(t));
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1), Rr(0.15, 0.4);
  for (int n : {10, 60}) {
    Particle p;
    for (int i = 0; i < n; ++i) p.spheres.push_back({0.8 * Eigen::Vector3d(U(rng), U(rng), U(rng)), Rr(rng)});
    clumps.push_back(with_envelope(p));
  }
  // The random clumps fall into several pieces (the ones meeting the first ball's piece are
  // counted by flood fill over overlapping pairs): the union's pieces are all in the test.
  for (std::size_t c = 1; c < clumps.size(); ++c) {
    const auto& s = clumps[c].spheres;
    std::vector<bool> reached(s.size(), false);
    std::vector<std::size_t> todo{0};
    reached[0] = true;
    while (!todo.empty()) {
      const std::size_t i = todo.back();
      todo.pop_back();
      for (std::size_t j = 0; j < s.size(); ++j)
        if (!reached[j] && (s[i].centre - s[j].centre).norm() < s[i].radius + s[j].radius) reached[j] = true, todo.push_back(j);
    }
    EXPECT_LT(std::count(reached.begin(), reached.end(), true), std::ptrdiff_t(s.size())) << "clump " << c;
  }
  for (const Particle& p : clumps) {
    const MassProperties u = union_mass_properties(p);
    SCOPED_TRACE(p.spheres.size());
    expect_within_monte_carlo(p, u, 4'000'000);
  }
}

// Eight balls from a fit of CLUMP's femur (mm), the last one inside the second: its power cell
// stood between the second and the seventh, so their crease was clipped only by the balls
// neighbouring both in the diagram with it, and kept arcs that lie inside the first and third
// balls (props of the ten balls of the fit's minimal failing set gave 18468 with a phantom
// cavity of 4647 and two pieces for 12056). The buried ball is now taken out of the diagram
// before the neighbours are read; the Monte Carlo check is the independent one.
TEST(UnionMass, ABallInsideAnotherDoesNotHideItsContainersNeighbours) {
  Particle p;
  p.spheres = {
      {{0.75261624891675183, 1.8137136149919684, -0.66317059457722394}, 11.707872710894449},
      {{0.82143003215546173, 1.9479373781943821, -4.5344339333074686}, 12.012300017203037},
      {{-2.9178505193640945, 1.8916248819855355, 5.6798464637159043}, 11.066698736644186},
      {{-0.96700763089239672, -1.1769212392103157, -4.3983341355912273}, 10.569644168575953},
      {{-5.6484363291585282, 1.8685336963458212, -0.74149817905691862}, 7.5500014089071223},
      {{1.0973169243523273, 12.083833254200272, -3.9338647176546147}, 5.2619281808256515},
      {{-5.4592114333647714, 1.8420326359241415, 2.5506513426992967}, 7.9111639249336125},
      {{-5.4079375000000027, 5.0074999999999932, -7.0488717948717863}, 4.5591434522248919}};
  const Particle q = with_envelope(p);
  const MassProperties u = union_mass_properties(q);
  EXPECT_NEAR(u.volume / 11733.1730364656, 1.0, 1e-9);  // pinned: the Monte Carlo below is its check
  expect_within_monte_carlo(q, u, 4'000'000);
}

TEST(UnionMass, DoesNotDependOnWhereTheClumpIs) {
  // The reference (a cavity) and a random clump of 60 in pieces, moved by t: the same volume and
  // inertia, the centroid moved by t. The arrangements differ only in rounding (the integrals run
  // about the bounding box's centre), so 1e-10 relative, well above 1e-12 and far below any
  // geometric slip (a lost arc of these balls moves V by > 1e-6).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1), Rr(0.15, 0.4);
  Particle clump;
  for (int i = 0; i < 60; ++i) clump.spheres.push_back({0.8 * Eigen::Vector3d(U(rng), U(rng), U(rng)), Rr(rng)});
  clump = with_envelope(clump);
  for (const Particle& p : {generate_regular_particle({}).particle, clump}) {
    const Eigen::Vector3d t(0.3, -0.2, 0.25);
    Particle moved = p;
    for (auto& s : moved.spheres) s.centre += t;
    moved = with_envelope(moved);
    const MassProperties a = union_mass_properties(p), b = union_mass_properties(moved);
    EXPECT_NEAR(a.volume, b.volume, 1e-10 * a.volume);
    EXPECT_LE((b.centroid - a.centroid - t).norm(), 1e-10);
    EXPECT_LE((a.inertia - b.inertia).norm(), 1e-10 * a.inertia.norm());
  }
}

TEST(UnionMass, ReferenceParticleCoreIsAnEmptyCavity) {
  // The paper's reference: 300 balls of 0.2 R in a shell 0.05 R deep around an empty core, which
  // the solid (mass_properties) includes and the union leaves out. The core lies within the
  // innermost reach of the balls' inner faces, |X_k| − R_k ≥ 1 − 0.05 − 2·0.2 = 0.55 R, and holds
  // the ball of radius min_k(|X_k| − R_k) at least; the union lies within the solid.
  RegularParticleOptions o;
  const Particle p = generate_regular_particle(o).particle;
  const MassProperties u = union_mass_properties(p);
  const MassProperties solid = mass_properties(p);
  double inner = 1;
  for (const auto& s : p.spheres) inner = std::min(inner, s.centre.norm() - s.radius);
  const double cavity = solid.volume - u.volume;
  EXPECT_GT(cavity, 4.0 / 3.0 * kPi * std::pow(inner, 3));
  EXPECT_LT(cavity, 4.0 / 3.0 * kPi * std::pow(0.8, 3));  // the outer faces reach 0.95 R and more
  EXPECT_GT(u.area, solid.area);  // the cavity's walls are boundary too
  expect_within_monte_carlo(p, u, 4'000'000);
}

namespace {

// A hollow shell of balls around `centre`: the paper's reference (300 balls of 0.2 R at 0.9 R),
// moved. Its solid, computed radially from its own centre, is an independent value of what the
// filled union must be.
Particle hollow_at(const Eigen::Vector3d& centre, double scale = 1.0) {
  RegularParticleOptions o;
  Particle p = generate_regular_particle(o).particle;
  for (auto& s : p.spheres) s.centre = centre + scale * s.centre, s.radius *= scale;
  p.enveloping_radius = scale;
  return p;
}

Particle joined(const std::vector<Particle>& parts) {
  Particle p;
  for (const auto& q : parts) p.spheres.insert(p.spheres.end(), q.spheres.begin(), q.spheres.end());
  return with_envelope(p);
}

// Both converge to 1e-12 of their R-normalised values, over different arrangements and rules.
void expect_same_body(const MassProperties& a, const MassProperties& b, double R) {
  EXPECT_NEAR(a.volume, b.volume, 1e-11 * b.volume);
  EXPECT_NEAR(a.area, b.area, 1e-11 * b.area);
  EXPECT_LE((a.centroid - b.centroid).norm(), 1e-11 * R);
  EXPECT_LE((a.inertia - b.inertia).norm(), 1e-11 * b.inertia.norm());
}

}  // namespace

TEST(UnionShells, ReferenceParticleHasOnePieceAndOneCavityItsCore) {
  RegularParticleOptions o;
  const Particle p = generate_regular_particle(o).particle;
  const UnionProperties u = union_properties(p);
  const MassProperties solid = mass_properties(p);
  EXPECT_EQ(u.pieces, 1u);
  EXPECT_EQ(u.cavities, 1u);
  EXPECT_EQ(u.degenerate_loops, 0u);
  // Filled: the radial solid, integrated over the outer surface alone by another builder.
  expect_same_body(u.filled, solid, 1);
  expect_same_body(u.union_body, union_mass_properties(p), 1);
  ASSERT_EQ(u.shells.size(), 2u);
  const UnionShell& core = u.shells[0].cavity ? u.shells[0] : u.shells[1];
  EXPECT_NEAR(core.volume, solid.volume - u.union_body.volume, 1e-11);
  EXPECT_NEAR(core.volume, u.cavity_volume, 1e-11);
  // The generator spreads the balls evenly around O: the core's centroid within 0.01 R of it.
  EXPECT_LT(core.centroid.norm(), 1e-2);
  EXPECT_NEAR(core.area + u.filled.area, u.union_body.area, 1e-11 * u.union_body.area);
}

TEST(UnionShells, SubspheresReachingTheSurfaceAndTheCoreHaveAFaceOnEach) {
  // A reference ball that reaches both the outer surface and the core has an exposed part in two
  // faces, one on each shell (never two on one: a ball's exposed part on one shell is connected
  // here, the balls being spread evenly).
  RegularParticleOptions o;
  const Particle p = generate_regular_particle(o).particle;
  const UnionFaces f = union_faces(union_surface(p));
  std::vector<int> per_sphere(p.spheres.size(), 0);
  for (std::uint32_t k : f.face_sphere) ++per_sphere[k];
  const int two = int(std::count(per_sphere.begin(), per_sphere.end(), 2));
  EXPECT_GT(two, 0);
  EXPECT_EQ(f.shells, 2u);
  for (std::uint32_t i = 0; i < f.face_sphere.size(); ++i)
    for (std::uint32_t j = i + 1; j < f.face_sphere.size(); ++j)
      if (f.face_sphere[i] == f.face_sphere[j]) {
        EXPECT_NE(f.shell[i], f.shell[j]);
      }
  // The shells' areas add up to the union's.
  const UnionProperties u = union_properties(p);
  double sum = 0;
  for (const UnionShell& s : u.shells) sum += s.area;
  EXPECT_NEAR(sum, u.union_body.area, 1e-11 * sum);
}

TEST(UnionShells, TwoHollowClumpsSideBySideAreTwoPiecesWithACavityEach) {
  // Not a radial graph from any point: each hollow shell's solid from its own centre is the
  // independent value, and the filled union is their sum (they do not touch).
  const Particle a = hollow_at({-1.2, 0.1, 0.0}), b = hollow_at({1.3, -0.2, 0.4}, 0.8);
  const Particle p = joined({a, b});
  const UnionProperties u = union_properties(p);
  EXPECT_EQ(u.pieces, 2u);
  EXPECT_EQ(u.cavities, 2u);
  const MassProperties ma = mass_properties(hollow_at({0, 0, 0})), mb = mass_properties(hollow_at({0, 0, 0}, 0.8));
  const double V = ma.volume + mb.volume;
  EXPECT_NEAR(u.filled.volume, V, 1e-11 * V);
  const Eigen::Vector3d c = (ma.volume * Eigen::Vector3d(-1.2, 0.1, 0.0) + mb.volume * Eigen::Vector3d(1.3, -0.2, 0.4) +
                             ma.volume * ma.centroid + mb.volume * mb.centroid) /
                            V;
  EXPECT_LE((u.filled.centroid - c).norm(), 1e-11 * 3);
  for (const UnionShell& s : u.shells) EXPECT_EQ(s.inside_cavity, -1);
}

TEST(UnionShells, BallFloatingInTheCoreIsAPieceInsideTheCavity) {
  // A ball of 0.3 R at the reference's centre touches none of the shell's balls (their inner
  // reach is ≥ 0.55 R): two pieces, one inside the core. The filled solid is the reference's
  // solid (the ball lies inside it); the union adds the ball's volume to the shell's union.
  RegularParticleOptions o;
  const Particle shell = generate_regular_particle(o).particle;
  Particle p = shell;
  p.spheres.push_back({{0.02, -0.01, 0.03}, 0.3});
  const UnionProperties u = union_properties(p);
  EXPECT_EQ(u.pieces, 2u);
  EXPECT_EQ(u.cavities, 1u);
  expect_same_body(u.filled, mass_properties(shell), 1);
  const double ball_volume = 4.0 / 3.0 * kPi * 0.027;
  EXPECT_NEAR(u.union_body.volume, union_mass_properties(shell).volume + ball_volume, 1e-11);
  EXPECT_NEAR(u.cavity_volume, u.filled.volume - u.union_body.volume, 1e-15);
  int floating = 0;
  for (const UnionShell& s : u.shells)
    if (!s.cavity && s.inside_cavity >= 0) {
      ++floating;
      EXPECT_TRUE(u.shells[std::size_t(s.inside_cavity)].cavity);
      EXPECT_NEAR(s.volume, ball_volume, 1e-12);
    }
  EXPECT_EQ(floating, 1);
}

TEST(UnionShells, ClumpsWithoutCavitiesAreTheirUnion) {
  // The chain of five and random clumps in several pieces: no cavity, filled = union exactly
  // (the same sums), pieces counted.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1), Rr(0.1, 0.35);
  Particle p;
  for (int i = 0; i < 60; ++i) p.spheres.push_back({{1.5 * U(rng), 1.5 * U(rng), 1.5 * U(rng)}, Rr(rng)});
  p = with_envelope(p);
  const UnionProperties u = union_properties(p);
  EXPECT_EQ(u.cavities, 0u);
  EXPECT_GT(u.pieces, 1u);
  EXPECT_EQ(u.filled.volume, u.union_body.volume);
  double sum = 0;
  for (const UnionShell& s : u.shells) sum += s.volume;
  EXPECT_NEAR(sum, u.union_body.volume, 1e-12 * sum);
}
