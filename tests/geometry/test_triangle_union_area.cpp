// The area of a triangle inside a union of balls against closed forms (a triangle in one ball,
// a whole disc, a lens-cut pair, half and quarter discs at an edge and a corner, coincident and
// tangent balls) and against a dense midpoint sampling of random configurations, in planes of
// any tilt. Lengths unitless. Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "geometry/shape/triangle_union_area.hpp"
#include "test_support.hpp"

using namespace qsphere;

namespace {
constexpr double kPi = std::numbers::pi;

// A frame of the plane through o with normal n: points o + x e1 + y e2.
struct Plane {
  Eigen::Vector3d o, e1, e2, n;
  Eigen::Vector3d at(double x, double y) const { return o + x * e1 + y * e2; }
};
Plane tilted(const Eigen::Vector3d& o, const Eigen::Vector3d& n) {
  Plane p{o, {}, {}, n.normalized()};
  p.e1 = p.n.unitOrthogonal();
  p.e2 = p.n.cross(p.e1);
  return p;
}
const Plane kPlanes[] = {tilted({0, 0, 0}, {0, 0, 1}), tilted({0.3, -0.2, 0.5}, {1, 2, -2}), tilted({-5, 4, 2}, {0.1, -1, 0.3})};

// A ball meeting the plane in the disc of centre (x, y), radius ρ, its centre h off the plane.
Sphere ball(const Plane& p, double x, double y, double rho, double h) { return {p.at(x, y) + h * p.n, std::hypot(rho, h)}; }

// Closed forms are met to rounding: the pieces are circles and segments of size ~1, each exact
// to a few ε; 1e-13 leaves margin.
constexpr double kTol = 1e-13;

}  // namespace

TEST(TriangleUnionArea, ClosedFormsInPlanesOfAnyTilt) {
  for (const Plane& P : kPlanes) {
    const Eigen::Vector3d a = P.at(0, 0), b = P.at(4, 0), c = P.at(0, 3);  // a right angle at a, area 6
    // Inside one large ball: the whole triangle.
    const Sphere big{P.at(1, 1) + 0.5 * P.n, 10};
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, std::span(&big, 1)), 6.0, kTol);
    // A disc strictly inside: πρ².
    const Sphere one = ball(P, 1, 1, 0.5, 0.3);
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, std::span(&one, 1)), kPi * 0.25, kTol);
    // Two discs of radius ρ at distance d: 2πρ² − lens, lens = 2ρ² acos(d/2ρ) − (d/2)√(4ρ² − d²).
    const double rho = 0.4, d = 0.5;
    const std::vector<Sphere> pair{ball(P, 1, 0.9, rho, -0.2), ball(P, 1 + d, 0.9, rho, 0.35)};
    const double lens = 2 * rho * rho * std::acos(d / (2 * rho)) - d / 2 * std::sqrt(4 * rho * rho - d * d);
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, pair), 2 * kPi * rho * rho - lens, kTol);
    // Centred on the edge a–b: half the disc; on the right-angled corner a: a quarter.
    const Sphere edge = ball(P, 2, 0, 0.5, 0.1), corner = ball(P, 0, 0, 0.5, -0.2);
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, std::span(&edge, 1)), kPi * 0.25 / 2, kTol);
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, std::span(&corner, 1)), kPi * 0.25 / 4, kTol);
    // The same ball twice counts once; a ball tangent to the plane, or missing it, adds nothing.
    const Sphere tangent{P.at(2, 1) + 0.3 * P.n, 0.3}, missing{P.at(2, 1) - 0.5 * P.n, 0.3};
    const std::vector<Sphere> with_tangent{one, one, tangent, missing};
    EXPECT_NEAR(triangle_area_inside_balls(a, b, c, with_tangent), kPi * 0.25, kTol);
    EXPECT_EQ(triangle_area_inside_balls(a, b, c, std::span(&missing, 1)), 0.0);
    // Orientation of the triangle does not matter (the area is unsigned).
    EXPECT_NEAR(triangle_area_inside_balls(a, c, b, pair), 2 * kPi * rho * rho - lens, kTol);
  }
}

TEST(TriangleUnionArea, RandomUnionsMatchADenseSampling) {
  // Midpoint sampling on an n × n grid over the triangle's box (n = 2000, h ≈ 2e-3): each of the
  // ~P/h cells a boundary of length P ≲ 20 cuts is off by at most one cell's area, at random, so
  // the error is ~√(P/h)·h²/3 ≈ 1e-4 absolute, ~2e-5 of the area (observed: ≤ 1e-5). 1e-4 of
  // the area is five times that and still far below what a missing arc or edge piece costs
  // (≳ 0.05 of the area).
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Plane& P = kPlanes[seed % 3];
    // Edges of irrational slope in the grid's units: an edge through a row of midpoints (slope
    // 1/8 here would put every seventh column's on it) biases the count by O(h).
    const double by = 0.5 + 0.01 * std::numbers::pi, cx = 1 + 0.01 * std::numbers::sqrt2;
    const Eigen::Vector3d a = P.at(0, 0), b = P.at(4, by), c = P.at(cx, 3.5);
    std::vector<Sphere> balls;
    for (std::uint64_t k = 0; k < 8; ++k) {
      const double x = -0.5 + 5 * counter_uniform(seed, 1, k), y = -0.5 + 4.5 * counter_uniform(seed, 2, k);
      const double rho = 0.2 + 0.9 * counter_uniform(seed, 3, k), h = counter_uniform(seed, 4, k) - 0.5;
      balls.push_back(ball(P, x, y, rho, h));
    }
    const double exact = triangle_area_inside_balls(a, b, c, balls);
    // The sampling: points of the plane inside the triangle (barycentric) and inside a ball.
    const int n = 2000;
    const Eigen::Vector2d A(0, 0), B(4, by), C(cx, 3.5);
    auto inside_t = [&](const Eigen::Vector2d& q) {
      auto side = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v, const Eigen::Vector2d& w) {
        return (v - u).x() * (w - u).y() - (v - u).y() * (w - u).x();
      };
      return side(A, B, q) >= 0 && side(B, C, q) >= 0 && side(C, A, q) >= 0;
    };
    double hits = 0;
    const double x0 = 0, y0 = 0, hx = 4.0 / n, hy = 3.5 / n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector2d q(x0 + (i + 0.5) * hx, y0 + (j + 0.5) * hy);
        if (!inside_t(q)) continue;
        const Eigen::Vector3d x = P.at(q.x(), q.y());
        for (const Sphere& s : balls)
          if ((x - s.centre).squaredNorm() <= s.radius * s.radius) {
            hits += 1;
            break;
          }
      }
    const double sampled = hits * hx * hy, area = 0.5 * std::abs((B - A).x() * (C - A).y() - (B - A).y() * (C - A).x());
    EXPECT_NEAR(exact, sampled, 1e-4 * area) << "seed " << seed;
    EXPECT_GT(exact, 0.05 * area) << "seed " << seed << ": a configuration that tests something";
  }
}
