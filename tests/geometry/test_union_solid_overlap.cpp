// |U ∩ M| of a union of balls and a mesh solid against closed forms (a ball in a cube, a ball
// cut by one face, by six, a cube inside a ball) and against a dense sampling of random clumps
// crossing an octahedron. Lengths unitless. Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "geometry/base/error.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

using namespace qsphere;

namespace {
constexpr double kPi = std::numbers::pi;

SolidMesh cube(double a) {  // [−a, a]³
  PolygonSoup s;
  for (int i = 0; i < 8; ++i) s.vertices.push_back(a * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  s.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {1, 3, 7, 5}, {0, 4, 6, 2}};
  return make_solid_mesh(s, "cube");
}

SolidMesh octahedron(double a) {  // |x| + |y| + |z| ≤ a
  PolygonSoup s;
  s.vertices = {{a, 0, 0}, {-a, 0, 0}, {0, a, 0}, {0, -a, 0}, {0, 0, a}, {0, 0, -a}};
  for (std::uint32_t x : {0u, 1u})
    for (std::uint32_t y : {2u, 3u})
      for (std::uint32_t z : {4u, 5u}) {
        const double sgn = (x == 0 ? 1 : -1) * (y == 2 ? 1 : -1) * (z == 4 ? 1 : -1);
        s.faces.push_back(sgn > 0 ? std::vector<std::uint32_t>{x, y, z} : std::vector<std::uint32_t>{x, z, y});
      }
  return make_solid_mesh(s, "octahedron");
}

// The octahedron with each face split into 4^level coplanar triangles (CLUMP's example file has
// level 4: 2048 triangles).
SolidMesh subdivided_octahedron(int level) {
  const SolidMesh o = octahedron(1.0);
  PolygonSoup s;
  std::vector<std::array<Eigen::Vector3d, 3>> tris;
  for (const auto& t : o.triangles) tris.push_back({o.vertices[t[0]], o.vertices[t[1]], o.vertices[t[2]]});
  for (int l = 0; l < level; ++l) {
    std::vector<std::array<Eigen::Vector3d, 3>> next;
    for (const auto& [a, b, c] : tris) {
      const Eigen::Vector3d ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
      next.push_back({a, ab, ca});
      next.push_back({ab, b, bc});
      next.push_back({ca, bc, c});
      next.push_back({ab, bc, ca});
    }
    tris.swap(next);
  }
  for (const auto& t : tris) {
    const auto i = std::uint32_t(s.vertices.size());
    s.vertices.insert(s.vertices.end(), t.begin(), t.end());
    s.faces.push_back({i, i + 1, i + 2});
  }
  return make_solid_mesh(s, "subdivided octahedron");
}

double ball_volume(double r) { return 4.0 / 3 * kPi * r * r * r; }
double cap(double r, double h) { return kPi * h * h * (3 * r - h) / 3; }  // height h of a ball of radius r

// The integrals are exact to their budget (1e-10) and rounding; 1e-9 of the unit cube's scale.
constexpr double kTol = 1e-9;

void expect_overlap(const std::vector<Sphere>& balls, const SolidMesh& m, double common, const char* what) {
  const UnionSolidOverlap o = union_solid_overlap(balls, m);
  EXPECT_NEAR(o.common, common, kTol) << what;
  EXPECT_NEAR(o.union_only, o.union_volume - common, kTol) << what;
  EXPECT_NEAR(o.solid_only, o.solid_volume - common, kTol) << what;
  EXPECT_NEAR(o.symmetric_difference, o.union_volume + o.solid_volume - 2 * common, 2 * kTol) << what;
  EXPECT_LT(o.error, 1e-8) << what;
}

}  // namespace

TEST(UnionSolidOverlap, ABallAndACubeHaveTheirClosedForms) {
  const SolidMesh c = cube(1.0);
  expect_overlap({{{0.1, -0.05, 0.02}, 0.8}}, c, ball_volume(0.8), "a ball inside the cube");
  expect_overlap({{{0.9, 0, 0}, 0.5}}, c, ball_volume(0.5) - cap(0.5, 0.4), "a ball through the face x = 1");
  expect_overlap({{{0, 0, 0}, 1.2}}, c, ball_volume(1.2) - 6 * cap(1.2, 0.2), "a ball through all six faces, r < √2");
  expect_overlap({{{0.1, 0.2, -0.1}, 2.5}}, c, 8.0, "the cube inside a ball");
  expect_overlap({{{3, 0, 0}, 0.5}}, c, 0.0, "a ball outside");
  // Centred on a face, an edge, a corner (the circles meet the faces' diagonals and edges, and
  // corners lie on the spheres' great circles): ½, ¼, ⅛ of the ball.
  expect_overlap({{{1, 0, 0}, 0.5}}, c, ball_volume(0.5) / 2, "centred on a face");
  expect_overlap({{{1, 1, 0}, 0.5}}, c, ball_volume(0.5) / 4, "centred on an edge");
  expect_overlap({{{1, 1, 1}, 0.5}}, c, ball_volume(0.5) / 8, "centred on a corner");
  expect_overlap({{{0, 0, 0.5}, 0.5}}, c, ball_volume(0.5), "touching the face z = 1 from inside");
  // Tangencies: r = √2, the six caps' circles touch the cube's edges at their midpoints (and each
  // other there); r = √3, the sphere passes through the eight corners (the cube inside).
  const double s2 = std::numbers::sqrt2, s3 = std::numbers::sqrt3;
  expect_overlap({{{0, 0, 0}, s2}}, c, ball_volume(s2) - 6 * cap(s2, s2 - 1), "caps touching at the edges' midpoints");
  expect_overlap({{{0, 0, 0}, s3}}, c, 8.0, "the sphere through the corners");
  // A sphere through every vertex of a polyhedron (an icosphere, with vertices at ±x, ±y, ±z,
  // where the integration's default poles lie): the solid inside the ball.
  const SolidMesh ico = make_solid_mesh(test::icosphere_soup(2), "icosphere");
  expect_overlap({{{0, 0, 0}, 1.0}}, ico, solid_mass_properties(ico).volume, "a sphere through every vertex");
  // Two balls through the same face, overlapping each other: each ball minus its cap, less the
  // lens of the two, V = π(4r + d)(2r − d)²/12, which lies inside the cube (it reaches
  // x = 0.8 + √(r² − d²/4) ≈ 0.994 < 1).
  const double r = 0.4, d = 0.7;
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
  expect_overlap({{{0.8, -d / 2, 0}, r}, {{0.8, d / 2, 0}, r}}, c, 2 * (ball_volume(r) - cap(r, 0.2)) - lens,
                 "two overlapping balls through one face");
}

TEST(UnionSolidOverlap, RandomClumpsAcrossAnOctahedronMatchADenseSampling) {
  // Midpoint sampling on an n³ grid over [−1.2, 1.2]³ (n = 240, h = 0.01): the boundary cells
  // (area ~12 of ∂U and ∂M over h² ≈ 1.2e5 cells) are each off by at most h³ = 1e-6 at random,
  // so the error is ~√1.2e5 · 1e-6 / 3 ≈ 1e-4; 1e-3 is ten times that and far below a missing
  // patch or face piece (≳ 1e-2).
  const SolidMesh oct = octahedron(1.0);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    std::vector<Sphere> balls;
    for (std::uint64_t k = 0; k < 6; ++k) {
      const Eigen::Vector3d x = 0.8 * test::random_direction(seed, k) * std::cbrt(counter_uniform(seed, 5, k));
      balls.push_back({x, 0.25 + 0.3 * counter_uniform(seed, 6, k)});
    }
    const UnionSolidOverlap o = union_solid_overlap(balls, oct);
    const int n = 240;
    const double h = 2.4 / n;
    double common = 0, in_u = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < n; ++l) {
          const Eigen::Vector3d x(-1.2 + (i + 0.5) * h, -1.2 + (j + 0.5) * h, -1.2 + (l + 0.5) * h);
          bool u = false;
          for (const Sphere& s : balls) u = u || (x - s.centre).squaredNorm() <= s.radius * s.radius;
          if (!u) continue;
          in_u += 1;
          common += x.cwiseAbs().sum() <= 1.0;
        }
    common *= h * h * h;
    in_u *= h * h * h;
    EXPECT_NEAR(o.solid_volume, 4.0 / 3, 1e-14);
    EXPECT_NEAR(o.union_volume, in_u, 1e-3) << "seed " << seed;
    EXPECT_NEAR(o.common, common, 1e-3) << "seed " << seed;
    EXPECT_GT(o.union_only, 1e-2) << "seed " << seed << ": the clump sticks out";
    EXPECT_GT(o.common, 1e-2) << "seed " << seed;
  }
}

// Four inscribed balls near the vertex (0, −1, 0) in pairs symmetric about the y axis (a greedy
// start of `qsphere fit` on CLUMP's octahedron): the union builder leaves a zero-length crease arc
// where four spheres meet on the axis, so one sphere's exposed part came as three faces whose arcs
// did not close alone, and with a pole chosen per face the curved part counted whole spheres:
// |U ∩ M| = 0.274 for |U| = 0.108. Every ball lies in M (each touches faces), so |U ∩ M| = |U|.
TEST(UnionSolidOverlap, InscribedBallsMeetingOnASymmetryAxisCountOnce) {
  const std::vector<Sphere> balls = {
      {{0.035714285714285934, -0.4642857142857143, 0.035714285714285809}, 0.26805548212375474},
      {{-0.035714285714285574, -0.4642857142857143, -0.035714285714285698}, 0.2680554821237548},
      {{-0.035714285714285574, -0.75, -0.035714285714285698}, 0.10309826235529033},
      {{0.035714285714285934, -0.75, 0.035714285714285809}, 0.10309826235529015}};
  for (int level : {0, 4}) {
    const UnionSolidOverlap o = union_solid_overlap(balls, subdivided_octahedron(level));
    EXPECT_NEAR(o.common, o.union_volume, kTol) << "level " << level;
    EXPECT_NEAR(o.union_only, 0.0, kTol) << "level " << level;
    EXPECT_GT(o.union_volume, 0.1) << "level " << level;  // the four balls' union: 0.1084
  }
}

// The incremental state against fresh evaluations: 400 moves of one ball of a 12-ball clump on
// a subdivided octahedron (512 triangles), half of them accepted, some jumping far (out of M,
// onto another ball's centre, inside another ball, swallowing neighbours). Each term is the same
// function of the same local geometry, so the values agree to rounding of the sums (1e-12 of |M|
// is ~10³ times that); and with SolidOverlapper's evaluation to the integration budget (1e-9).
TEST(SolidOverlapState, OneBallMovesMatchFreshEvaluations) {
  const SolidMesh oct = subdivided_octahedron(3);
  const SolidOverlapper solid(oct);
  std::vector<Sphere> balls;
  const std::uint64_t seed = 7;
  for (std::uint64_t k = 0; k < 12; ++k)
    balls.push_back({0.7 * test::random_direction(seed, k) * std::cbrt(counter_uniform(seed, 1, k)),
                     0.15 + 0.25 * counter_uniform(seed, 2, k)});
  SolidOverlapState state(solid, balls);
  const double V = solid.solid_volume();
  int accepted = 0;
  for (std::uint64_t m = 0; m < 400; ++m) {
    const std::size_t k = std::size_t(counter_uniform(seed, 3, m) * double(balls.size())) % balls.size();
    Sphere b = balls[k];
    const double kind = counter_uniform(seed, 4, m);
    if (kind < 0.6) {  // a small step
      b.centre += 0.05 * test::random_direction(seed, 100 + m);
      b.radius = std::max(0.02, b.radius * (0.9 + 0.2 * counter_uniform(seed, 5, m)));
    } else if (kind < 0.75) {  // anywhere, possibly out of M
      b.centre = 1.3 * test::random_direction(seed, 200 + m) * counter_uniform(seed, 6, m);
    } else if (kind < 0.85) {  // onto another ball: coincident, or concentric inside it
      const Sphere& o = balls[(k + 1) % balls.size()];
      b.centre = o.centre;
      b.radius = kind < 0.8 ? o.radius : 0.5 * o.radius;
    } else {  // large: swallows its neighbours
      b.radius = 0.6 + 0.3 * counter_uniform(seed, 7, m);
    }
    const UnionSolidOverlap inc = state.propose(k, b);
    std::vector<Sphere> trial = balls;
    trial[k] = b;
    const UnionSolidOverlap fresh = SolidOverlapState(solid, trial).current();
    ASSERT_NEAR(inc.common, fresh.common, 1e-12 * V) << "move " << m;
    ASSERT_NEAR(inc.union_volume, fresh.union_volume, 1e-12 * V) << "move " << m;
    ASSERT_NEAR(inc.symmetric_difference, fresh.symmetric_difference, 2e-12 * V) << "move " << m;
    if (m % 40 == 0) {
      ASSERT_NEAR(inc.common, solid(trial).common, 1e-9) << "move " << m;
    }
    if (counter_uniform(seed, 8, m) < 0.5) {
      state.accept();
      balls = trial;
      ++accepted;
    }
  }
  EXPECT_GT(accepted, 150);
  const std::vector<Sphere> now = state.balls();
  for (std::size_t k = 0; k < balls.size(); ++k) {
    EXPECT_NEAR((now[k].centre - balls[k].centre).norm(), 0.0, 1e-14);
    EXPECT_NEAR(now[k].radius, balls[k].radius, 1e-14);
  }
  EXPECT_THROW(state.propose(balls.size(), balls[0]), InputError);
}

// A sphere through a vertex where four faces meet, the vertex at the circles' points nearest the
// integration pole's antipole: the solid-angle antiderivative's seam fell on an arc's end there
// and added half the ball (0.1266 for 0.0700). |U ∩ M| is continuous in r: the value at r = 0.3
// lies between those at 0.3 ∓ 1e-5 (they differ by ~9e-6; rounding is 1e-15).
TEST(UnionSolidOverlap, ASphereThroughAVertexIsContinuousInItsRadius) {
  const SolidMesh oct = octahedron(1.0);
  const auto common = [&](double r) { return union_solid_overlap(std::vector<Sphere>{{{0, 0, -0.7}, r}}, oct).common; };
  const double below = common(0.3 - 1e-5), at = common(0.3), above = common(0.3 + 1e-5);
  EXPECT_LT(below, at);
  EXPECT_LT(at, above);
  EXPECT_NEAR(at, 0.5 * (below + above), 1e-9);
}

// The gradient against central differences of the exact value (h = 1e-5: the difference's
// truncation error h²·f''' ~ 1e-10 and its rounding 1e-16/h ~ 1e-11, so 1e-6 of the gradient's
// scale, the balls' surface area ~0.1–1, is 10⁴ times both), on a clump crossing a subdivided
// octahedron's faces and edges.
TEST(SolidOverlapState, GradientMatchesCentralDifferences) {
  const SolidMesh oct = subdivided_octahedron(2);
  const SolidOverlapper solid(oct);
  const std::vector<Sphere> balls = {{{0.6, 0.1, 0.05}, 0.45}, {{0.1, 0.5, -0.2}, 0.4}, {{-0.3, -0.2, 0.3}, 0.55},
                                     {{0.0, 0.0, -0.7}, 0.3}};
  SolidOverlapState state(solid, balls);
  const double h = 1e-5;
  for (std::size_t k = 0; k < balls.size(); ++k) {
    const Eigen::Vector4d g = state.gradient(k);
    for (int c = 0; c < 4; ++c) {
      Sphere up = balls[k], down = balls[k];
      if (c < 3) up.centre[c] += h, down.centre[c] -= h;
      else up.radius += h, down.radius -= h;
      const double fd = (state.propose(k, up).symmetric_difference - state.propose(k, down).symmetric_difference) / (2 * h);
      EXPECT_NEAR(g[c], fd, 1e-6) << "ball " << k << " component " << c;
    }
    EXPECT_GT(g.norm(), 1e-3) << "ball " << k;  // every ball crosses ∂M: a real test
  }
}
