// The exact deepest point: closed forms for one, two and three balls; never below dense sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/rays/deepest_point.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/model/regular_particle.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
// The largest R − ρ among cast values (holes skipped).
double max_depth(const RayCaster& c, const std::vector<double>& rho) {
  double zmax = -INFINITY;
  for (double r : rho)
    if (!std::isnan(r)) zmax = std::max(zmax, c.particle().enveloping_radius - r);
  return zmax;
}

double sampled_max_depth(const RayCaster& c, std::uint64_t rays) {
  const DirectionSampler s{rays, Measure::SolidAngle, false, 0};
  std::vector<double> rho(rays);
  c.cast(s, 0, rho);
  return max_depth(c, rho);
}
}  // namespace

TEST(DeepestPoint, OffCentreBallAtAntipode) {
  const double a = 0.3, r = 0.7;
  const RayCaster c(make_particle({{0, a, 0, r}}));
  const DeepestPoint d = deepest_point(c);
  EXPECT_NEAR(d.z, 1.0 - (r - a), 1e-15);  // ρ(−ŷ) = r − a, two roundings
  EXPECT_NEAR(d.direction.y(), -1.0, 1e-15);
}

TEST(DeepestPoint, TwoBallsOnTheCreasePointNearestO) {
  // Two equal balls, both containing O, centres ±(d,0,0): ρ is smallest on the crease circle
  // x = 0 of radius √(r² − d²), which lies at that distance from O in every direction of the
  // plane x = 0; the antipodal interior minima are hidden inside the other ball.
  const double d = 0.2, r = 0.8;
  const RayCaster c(make_particle({{d, 0, 0, r}, {-d, 0, 0, r}}));
  const DeepestPoint p = deepest_point(c);
  EXPECT_NEAR(p.z, 1.0 - std::sqrt(r * r - d * d), 1e-15);
  EXPECT_NEAR(p.direction.x(), 0.0, 1e-15);
  EXPECT_GE(p.z, sampled_max_depth(c, 200000));
}

TEST(DeepestPoint, TetrahedralClumpDeepestAtTheCornersOfThree) {
  // Four equal balls at a·v_i, v_i the vertices of a regular tetrahedron (v_i·v_j = −1/3). Each
  // corner where balls 1–3 meet lies in direction −v4, at angle γ (cos γ = 1/3) from their axes,
  // farther than any crease point, so z_max = 1 − (a/3 + √(r² − 8a²/9)).
  const double a = 0.4, r = 0.6;
  const double s = 1 / std::sqrt(3.0);
  const Eigen::Vector3d v[4] = {{s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}};
  Particle p;
  for (const auto& vi : v) p.spheres.push_back({a * vi, r});
  const RayCaster c(p);
  const DeepestPoint dp = deepest_point(c);
  const double h = a / 3 + std::sqrt(r * r - 8 * a * a / 9);
  EXPECT_NEAR(dp.z, 1.0 - h, 1e-14);  // trilateration: ~10 roundings of O(1) terms
  double best_align = 0;
  for (const auto& vi : v) best_align = std::max(best_align, -dp.direction.dot(vi));
  EXPECT_NEAR(best_align, 1.0, 1e-12);
  // (The fourth ball's hidden interior minimum points the same way, so the winning candidate may
  // be listed under it; the value is the corner's.)
  EXPECT_GE(dp.z, sampled_max_depth(c, 400000));
}

TEST(DeepestPoint, ReferenceParticleBoundsDenseSampling) {
  const Particle p = generate_regular_particle({}).particle;
  const RayCaster c(p);
  const DeepestPoint dp = deepest_point(c);
  const double zs = sampled_max_depth(c, 2000000);
  EXPECT_GE(dp.z, zs) << "every candidate is a true depth, and the deepest is a candidate";
  // 2e6 rays are ~2.5e-3 rad apart; the surface slope near a corner is below ~1, so the sampled
  // maximum is within ~2e-3 R of the true one.
  EXPECT_LT(dp.z - zs, 2e-3);
}

TEST(DeepestPoint, RandomStarShapedClumpsNeverBelowSampling) {
  // Every subsphere contains O, so every ρ_k is defined everywhere and the outer boundary is a
  // radial graph: the candidates are then complete and must bound any sample from above.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Particle p;
    for (std::size_t k = 0; k < 30; ++k) {
      const double r = 0.3 + 0.4 * counter_uniform(seed, 1, k);
      const double d = std::min(r, 1 - r) * counter_uniform(seed, 2, k);
      p.spheres.push_back({d * test::random_direction(seed, k), r});
    }
    const RayCaster c(p);
    EXPECT_GE(deepest_point(c).z, sampled_max_depth(c, 200000)) << seed;
  }
}

namespace {
// N balls of radius r with centres uniform in the ball of radius `spread` about O (seeded).
Particle concentric(std::size_t n, double r, double spread, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Particle p;
  p.enveloping_radius = 1;
  while (p.spheres.size() < n) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() <= 1) p.spheres.push_back({spread * x, r});
  }
  return p;
}

// The search before pruning: the point nearest O of every crease circle and both corners of every
// triple of mutually intersecting surfaces, each cast exactly; the largest z.
double all_candidates_max(const RayCaster& c) {
  const auto& s = c.particle().spheres;
  std::vector<Eigen::Vector3d> dirs;
  auto push = [&](const Eigen::Vector3d& p) {
    if (p.norm() > 0) dirs.push_back(p.normalized());
  };
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k].centre.norm() < s[k].radius) push(s[k].centre.norm() > 0 ? Eigen::Vector3d(-s[k].centre) : Eigen::Vector3d::UnitZ());
  for (std::size_t a = 0; a < s.size(); ++a)
    for (std::size_t b = a + 1; b < s.size(); ++b) {
      const auto circle = crease_circle(s[a], s[b]);
      if (!circle) continue;
      Eigen::Vector3d w = -circle->centre + circle->centre.dot(circle->axis) * circle->axis;
      if (w.norm() <= 1e-15 * (circle->centre.norm() + circle->radius)) w = circle->e1;
      push(circle->centre + circle->radius * w.normalized());
      for (std::size_t k = b + 1; k < s.size(); ++k) {
        Eigen::Vector3d pts[2];
        if (triple_points(s[a], s[b], s[k], pts) == 0) continue;
        push(pts[0]);
        push(pts[1]);
      }
    }
  std::vector<double> rho(dirs.size());
  c.cast(dirs, rho);
  return max_depth(c, rho);
}
}  // namespace

// 60 balls of radius 0.998 within 1e-3 of O: every pair meets and nearly every crease is hidden
// inside the union (by several balls, never by one), the case that made the search O(N³·⁸).
// Dropping hidden creases and taking corners only at kept arcs' ends must not change the answer:
// the same double as all 34,220 triples and 1,770 creases cast one by one.
TEST(DeepestPoint, HeavilyOverlappingBallsGiveTheValueOfTheFullCandidateSearch) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const RayCaster c(concentric(60, 0.998, 1e-3, seed));
    const DeepestPoint d = deepest_point(c);
    EXPECT_EQ(d.z, all_candidates_max(c)) << seed;
    EXPECT_LT(d.candidates, 2000u) << "hidden creases must not give candidates";
  }
}

// The same kind of particle at N = 1000 answers in about a second (it took 111 s): bounded time,
// and never below dense sampling (10⁵ rays; the exact maximum bounds every sample).
TEST(DeepestPoint, ThousandHeavilyOverlappingBallsNeverBelowSampling) {
  const RayCaster c(concentric(1000, 0.998, 1e-3, 7));
  const DeepestPoint d = deepest_point(c);
  EXPECT_GE(d.z, sampled_max_depth(c, 100000));
  EXPECT_LT(d.z, 0.01);  // every ray leaves some ball beyond 0.997 - 1e-3
}

// Beyond kMaxOverlappingPairs the search is refused before any list is built, naming the rule.
TEST(DeepestPoint, TooManyOverlappingPairsAreRefusedNamingTheBound) {
  const RayCaster c(concentric(8000, 0.998, 1e-3, 3));  // 3.2e7 pairs
  try {
    (void)deepest_point(c);
    FAIL() << "not refused";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 25000000 pairs of its 8000 subspheres overlap"), std::string::npos) << e.what();
  }
}

// union_boundary_spheres (what render keeps) against sampling each sphere's surface: a sphere
// with a sampled point outside every other ball must be kept, and a kept one must show such a
// point among 20,000 samples, or 10⁶ more where its exposed part is small (seen: 2 of 90 spheres
// needed them). 40 balls of radii 0.2–0.5 within 0.5 of O, and 50 heavily overlapping ones,
// where many are hidden.
TEST(UnionBoundary, KeptSpheresAreThoseWithSurfaceOutsideEveryOtherBall) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1), rad(0.2, 0.5);
  std::normal_distribution<double> g;
  std::vector<std::vector<Sphere>> cases{concentric(50, 0.998, 1e-3, 9).spheres, {}};
  while (cases[1].size() < 40) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() <= 1) cases[1].push_back({0.5 * x, rad(rng)});
  }
  for (const auto& s : cases) {
    const std::vector<bool> on = union_boundary_spheres(s);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      // Whether one of `samples` random points of sphere k lies outside every other ball.
      auto sampled_outside = [&](int samples) {
        for (int i = 0; i < samples; ++i) {
          const Eigen::Vector3d p = s[k].centre + s[k].radius * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
          bool inside_other = false;
          for (std::size_t j = 0; j < s.size() && !inside_other; ++j)
            inside_other = j != k && (p - s[j].centre).norm() < s[j].radius;
          if (!inside_other) return true;
        }
        return false;
      };
      // A kept sphere whose exposed part the 20,000 samples missed gets 10⁶ more.
      const bool outside = sampled_outside(20000) || (on[k] && sampled_outside(1000000));
      EXPECT_EQ(bool(on[k]), outside) << "sphere " << k << " of " << s.size();
      kept += on[k];
    }
    EXPECT_GT(kept, 0u);
    if (s.size() == 50) {
      EXPECT_LT(kept, 40u) << "many of the overlapping balls are hidden";
    }
  }
}

namespace {
// The defining property of sphere_adjacency, checked by brute force: a point of sphere k lies
// outside every other ball iff k is unburied and the point lies outside each of k's neighbours.
// Points within 1e-9 of another ball's surface are skipped (the two tests may round apart there;
// a near-duplicate's surface lies within 1e-8 of its merged twin's, so those are skipped too).
void expect_adjacency_exact(const std::vector<Sphere>& s, int samples_per_sphere, std::uint64_t seed) {
  const SphereAdjacency adj = sphere_adjacency(s);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::size_t checked = 0, outside = 0;
  for (std::uint32_t k = 0; k < s.size(); ++k) {
    for (int i = 0; i < samples_per_sphere; ++i) {
      const Eigen::Vector3d p = s[k].centre + s[k].radius * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      bool brute_outside = true, close = false;
      for (std::uint32_t j = 0; j < s.size(); ++j) {
        if (j == k) continue;
        const double e = (p - s[j].centre).norm() - s[j].radius;
        close = close || std::abs(e) < 1e-8 * s[j].radius + 1e-9;
        brute_outside = brute_outside && e >= 0;
      }
      if (close) continue;
      bool adj_outside = !adj.buried[k];
      for (std::uint32_t l : adj.neighbours[k]) adj_outside = adj_outside && (p - s[l].centre).norm() >= s[l].radius;
      ASSERT_EQ(adj_outside, brute_outside) << "sphere " << k << " of " << s.size();
      ++checked;
      outside += brute_outside;
    }
  }
  EXPECT_GT(checked, 0u);
  EXPECT_GT(outside, 0u);
}
}  // namespace

TEST(SphereAdjacency, PowerNeighboursClipEachSphereExactlyAsEveryBallDoes) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1), rad(0.05, 0.5);
  std::vector<std::vector<Sphere>> cases;
  // Random clumps of mixed radii, sparse and dense.
  for (double spread : {2.0, 0.6}) {
    std::vector<Sphere> s;
    for (int i = 0; i < 300; ++i) s.push_back({{spread * u(rng), spread * u(rng), spread * u(rng)}, rad(rng)});
    cases.push_back(s);
  }
  // Nested chains (a ⊂ b ⊂ c, b not a power neighbour of everything a clips), internal
  // tangency, an exact and a near duplicate, a ball inside one it does not neighbour.
  cases.push_back({{{0, 0, 0}, 1.0}, {{0.3, 0, 0}, 0.6}, {{0.5, 0, 0}, 0.3}, {{0.7, 0, 0}, 0.3}, {{1.1, 0, 0}, 0.4},
                   {{0, 0.5, 0}, 0.5}, {{0, 0.5, 0}, 0.5}, {{0, 0.5, 1e-10}, 0.5 + 1e-10}, {{0.2, 0.2, 0.9}, 0.3},
                   {{-0.5, 0, 0}, 0.5}});
  // All centres in a plane, all on a line (a 2- and a 1-dimensional triangulation), one ball.
  std::vector<Sphere> plane, line;
  for (int i = 0; i < 60; ++i) plane.push_back({{u(rng), u(rng), 0}, rad(rng)});
  for (int i = 0; i < 30; ++i) line.push_back({{0.1 * i, 0, 0}, rad(rng)});
  cases.push_back(plane);
  cases.push_back(line);
  cases.push_back({{{0.1, 0.2, 0.3}, 0.7}});
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(c);
    expect_adjacency_exact(cases[c], 300, 100 + c);
  }
}

TEST(SphereAdjacency, DenseOverlapKeepsFewNeighboursYetClipsExactly) {
  // 2000 balls of 0.9 within 0.1 of O: ~2·10⁶ overlapping pairs, yet each ball's cell has a
  // few dozen neighbours, which still clip every sphere as all 2000 balls do.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Sphere> s;
  while (s.size() < 2000) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() <= 1) s.push_back({0.1 * x, 0.9});
  }
  const SphereAdjacency adj = sphere_adjacency(s);
  std::size_t listed = 0;
  for (const auto& a : adj.neighbours) listed += a.size();
  EXPECT_LT(listed, 2000u * 40u);
  const auto sweep = surface_neighbours(s, buried_spheres(s));
  std::size_t all = 0;
  for (const auto& a : sweep) all += a.size();
  EXPECT_GT(all, 2000u * 1000u);
  expect_adjacency_exact(s, 20, 9);
}
