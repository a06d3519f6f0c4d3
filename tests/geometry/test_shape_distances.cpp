// The distances between a union of balls and a mesh solid: the Hausdorff brackets and the surface
// fraction against closed forms (a ball in a cube), and each attained value against a brute-force
// distance over every triangle; the brackets always hold the truth. The mesh's unit.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/base/error.hpp"
#include "geometry/mesh/triangle_measures.hpp"
#include "geometry/shape/shape_distances.hpp"
#include "test_meshes.hpp"

using namespace qsphere;

namespace {

SolidMesh cube(double a) {  // [−a, a]³
  PolygonSoup s;
  for (int i = 0; i < 8; ++i) s.vertices.push_back(a * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  s.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {1, 3, 7, 5}, {0, 4, 6, 2}};
  return make_solid_mesh(s, "cube");
}

// The area of the disc of radius b about the centre of the square [−1, 1]², for b ≤ √2.
double disc_in_square(double b) {
  if (b <= 1) return std::numbers::pi * b * b;
  const auto F = [b](double x) { return 0.5 * (x * std::sqrt(b * b - x * x) + b * b * std::asin(x / b)); };
  const double x0 = std::sqrt(b * b - 1);
  return 4 * (x0 + F(1) - F(x0));
}

// The distance from p to the mesh's solid by brute force: 0 inside, else the nearest triangle.
double distance_to_solid(const SolidMesh& m, const Eigen::Vector3d& p) {
  if (inside_solid(m, p)) return 0;
  double d = INFINITY;
  for (const auto& t : m.triangles) d = std::min(d, point_triangle_distance(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
  return d;
}

double distance_to_union(const std::vector<Sphere>& balls, const Eigen::Vector3d& p) {
  double s = INFINITY;
  for (const Sphere& b : balls) s = std::min(s, (p - b.centre).norm() - b.radius);
  return std::max(s, 0.0);
}

}  // namespace

TEST(ShapeDistances, ABallInACubeHasItsClosedForms) {
  // The ball of radius 1.5 about the centre of [−1, 1]³: it reaches r − 1 = 0.5 out of each face,
  // and leaves the corners √3 − 1.5 from it. A face point at ρ = √(x² + y² + 1) from the centre
  // is |ρ − 1.5| from the sphere, so within τ of it on the annulus (1.5 ∓ τ)² − 1 ≤ x² + y².
  const SolidMesh m = cube(1);
  const SolidOverlapper solid(m);
  const std::vector<Sphere> balls{{{0, 0, 0}, 1.5}};
  ShapeDistanceOptions o;
  o.tol = 1e-4;
  o.rel_tol = 2e-3;
  o.max_cells = 2000000;
  o.max_pieces = 2000000;
  o.surface_tolerance = 0.1;
  const ShapeDistances d = shape_distances(balls, m, solid, o);
  EXPECT_LE(d.union_to_solid.lower, 0.5 + 1e-12);
  EXPECT_GE(d.union_to_solid.upper, 0.5 - 1e-12);
  EXPECT_LE(d.union_to_solid.upper - d.union_to_solid.lower, 2e-3 * 0.5 * (1 + 1e-9)) << d.union_to_solid.cells << " cells";
  const double corner = std::sqrt(3.0) - 1.5;
  EXPECT_LE(d.solid_to_union.lower, corner + 1e-12);
  EXPECT_GE(d.solid_to_union.upper, corner - 1e-12);
  EXPECT_LE(d.solid_to_union.upper - d.solid_to_union.lower, std::max(1e-4, 2e-3 * corner) * (1 + 1e-9));
  const double a = std::sqrt(1.4 * 1.4 - 1), b = std::sqrt(1.6 * 1.6 - 1);
  const double exact = (disc_in_square(b) - disc_in_square(a)) / 4;  // of each face's area 4
  EXPECT_LE(d.surface.fraction, exact + 1e-12);
  EXPECT_GE(d.surface.fraction + d.surface.undecided, exact - 1e-12);
  EXPECT_LT(d.surface.undecided, 0.02) << "pieces down to 5 % of τ leave a thin band undecided";
}

TEST(ShapeDistances, TheAttainedValuesAreTheDistancesThereAndTheBracketsHoldASampledMaximum) {
  // A random clump against an ellipsoid's mesh: each lower value is the distance at its point
  // (by brute force over the 1280 triangles), and no sampled point of the set lies farther than
  // the upper value.
  const SolidMesh m = make_solid_mesh(test::icosphere_soup(3, 1.6, 1, 0.8), "ellipsoid");
  const SolidOverlapper solid(m);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Sphere> balls;
  for (int k = 0; k < 12; ++k) balls.push_back({{1.2 * u(rng), 0.7 * u(rng), 0.5 * u(rng)}, 0.35 + 0.2 * std::abs(u(rng))});
  const ShapeDistances d = shape_distances(balls, m, solid);
  const auto& us = d.union_to_solid;
  const auto& su = d.solid_to_union;
  EXPECT_NEAR(distance_to_solid(m, us.at), us.lower, 1e-12);
  EXPECT_LE(distance_to_union(balls, us.at), 0.0) << "the point lies in U";
  EXPECT_NEAR(distance_to_union(balls, su.at), su.lower, 1e-12);
  EXPECT_TRUE(inside_solid(m, su.at)) << "the point lies in M";
  double sampled_us = 0, sampled_su = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(1.8 * u(rng), 1.2 * u(rng), 1.0 * u(rng));
    if (distance_to_union(balls, p) == 0) sampled_us = std::max(sampled_us, distance_to_solid(m, p));
    if (inside_solid(m, p)) sampled_su = std::max(sampled_su, distance_to_union(balls, p));
  }
  EXPECT_LE(sampled_us, us.upper);
  EXPECT_LE(sampled_su, su.upper);
  EXPECT_GT(us.lower, 0) << "the clump reaches out of the ellipsoid";
  EXPECT_GT(su.lower, 0) << "and leaves some of it uncovered";
  const double size = std::cbrt(3 * solid.solid_volume() / (4 * std::numbers::pi));
  EXPECT_LE(us.upper - us.lower, std::max(1e-3 * size, 1e-2 * us.lower) * (1 + 1e-9)) << us.cells << " cells";
  EXPECT_LE(su.upper - su.lower, std::max(1e-3 * size, 1e-2 * su.lower) * (1 + 1e-9)) << su.cells << " cells";
  EXPECT_GE(d.surface.fraction, 0);
  EXPECT_LE(d.surface.fraction + d.surface.undecided, 1 + 1e-12);
}

TEST(ShapeDistances, OptionsThatCannotRunAreRefused) {
  const SolidMesh m = cube(1);
  const SolidOverlapper solid(m);
  const std::vector<Sphere> balls{{{0, 0, 0}, 1.0}};
  ShapeDistanceOptions o;
  o.tol = -1;
  EXPECT_THROW(shape_distances(balls, m, solid, o), InputError);
  o = {};
  o.max_depth = 17;
  EXPECT_THROW(shape_distances(balls, m, solid, o), InputError);
  EXPECT_THROW(shape_distances(std::vector<Sphere>{}, m, solid), InputError);
}
