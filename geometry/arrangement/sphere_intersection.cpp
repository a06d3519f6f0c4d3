// Crease circles and triple points of sphere surfaces. Particle frame and unit. Thread-safety:
// pure functions.
#include "geometry/arrangement/sphere_intersection.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace qsphere {

Eigen::Vector3d Circle3::at(double t) const {
  return centre + radius * (std::cos(t) * e1 + std::sin(t) * e2);
}

Eigen::Vector3d Circle3::tangent(double t) const {
  return radius * (-std::sin(t) * e1 + std::cos(t) * e2);
}

Circle3 make_circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double radius) {
  Circle3 c;
  c.centre = centre;
  c.axis = axis.normalized();
  c.e1 = c.axis.unitOrthogonal();
  c.e2 = c.axis.cross(c.e1);
  c.radius = radius;
  return c;
}

std::optional<Circle3> crease_circle(const Sphere& a, const Sphere& b) {
  const Eigen::Vector3d f = b.centre - a.centre;
  const double d = f.norm();
  if (!(d < a.radius + b.radius && d > std::abs(a.radius - b.radius))) return std::nullopt;
  const double s = (d * d + a.radius * a.radius - b.radius * b.radius) / (2 * d);
  const double h = std::sqrt(std::max(0.0, a.radius * a.radius - s * s));
  return make_circle(a.centre + (s / d) * f, -f, h);
}

std::optional<Circle3> silhouette_circle(const Sphere& s) {
  const double a = s.centre.norm(), r = s.radius;
  if (!(a > r)) return std::nullopt;
  const Eigen::Vector3d xh = s.centre / a;
  return make_circle(xh * (a - r * r / a), xh, r * std::sqrt(1 - (r / a) * (r / a)));
}

int triple_points(const Sphere& s1, const Sphere& s2, const Sphere& s3, Eigen::Vector3d out[2]) {
  const Eigen::Vector3d d12 = s2.centre - s1.centre, d13 = s3.centre - s1.centre;
  const double d = d12.norm();
  if (!(d > 0)) return 0;
  const Eigen::Vector3d ex = d12 / d;
  const double i = ex.dot(d13);
  Eigen::Vector3d ey = d13 - i * ex;
  const double j = ey.norm();
  if (!(j > 1e-14 * d)) return 0;  // collinear centres: the common points form a circle
  ey /= j;
  const Eigen::Vector3d ez = ex.cross(ey);
  const double r1 = s1.radius, r2 = s2.radius, r3 = s3.radius;
  const double x = (r1 * r1 - r2 * r2 + d * d) / (2 * d);
  const double y = (r1 * r1 - r3 * r3 + i * i + j * j) / (2 * j) - (i / j) * x;
  double z2 = r1 * r1 - x * x - y * y;
  // A near-tangent triple can round z² slightly negative: keep its (double) touching point.
  if (z2 < 0.0 && z2 > -1e-14 * r1 * r1) z2 = 0.0;
  if (z2 < 0.0) return 0;
  const double z = std::sqrt(z2);
  const Eigen::Vector3d base = s1.centre + x * ex + y * ey;
  out[0] = base + z * ez;
  out[1] = base - z * ez;
  return 2;
}

int sphere_two_planes(const Sphere& s, const Eigen::Vector3d& n1, double c1,
                      const Eigen::Vector3d& n2, double c2, Eigen::Vector3d out[2]) {
  const Eigen::Vector3d dir = n1.cross(n2);
  const double dd = dir.squaredNorm();
  if (!(dd > 1e-28)) return 0;
  // Point on the line: x0 = ((c1 n2 − c2 n1) × dir) / |dir|²... solved as a combination of n1, n2.
  const double g = n1.dot(n2);
  const double a = (c1 - c2 * g) / (1 - g * g), b = (c2 - c1 * g) / (1 - g * g);
  const Eigen::Vector3d x0 = a * n1 + b * n2;
  const Eigen::Vector3d u = dir / std::sqrt(dd);
  const Eigen::Vector3d w = x0 - s.centre;
  const double bq = w.dot(u), cq = w.squaredNorm() - s.radius * s.radius;
  const double disc = std::max(0.0, bq * bq - cq);
  out[0] = x0 + (-bq + std::sqrt(disc)) * u;
  out[1] = x0 + (-bq - std::sqrt(disc)) * u;
  return 2;
}

}  // namespace qsphere
