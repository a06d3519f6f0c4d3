// Triangle ∩ union of balls, by Green's theorem on its boundary: kept disc arcs and edge pieces.
// The caller's unit. Thread-safety: pure functions.
#include "geometry/shape/triangle_union_area.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere {

double triangle_area_inside_balls(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                  std::span<const Sphere> balls) {
  const Eigen::Vector3d cr = (b - a).cross(c - a);
  const double twice = cr.norm();
  if (!(twice > 0) || balls.empty()) return 0.0;
  const Eigen::Vector3d nu = cr / twice;
  // The discs where the balls meet the plane (identical ones once).
  std::vector<Sphere> discs;  // centre in the plane, radius ρ; the ball itself for the clipping
  std::vector<Sphere> owner;
  for (const Sphere& s : balls) {
    const double h = (s.centre - a).dot(nu);
    const double rho2 = s.radius * s.radius - h * h;
    if (!(rho2 > 0)) continue;
    const Sphere d{s.centre - h * nu, std::sqrt(rho2)};
    const bool dup = std::any_of(discs.begin(), discs.end(), [&](const Sphere& e) { return e.centre == d.centre && e.radius == d.radius; });
    if (dup) continue;
    discs.push_back(d);
    owner.push_back(s);
  }
  if (discs.empty()) return 0.0;
  const Eigen::Vector3d P[3] = {a, b, c};
  double twice_area = 0;  // ∮ ν·((x − a) × dx)
  // Disc arcs inside T and outside the other discs, walked counter-clockwise about ν (the disc,
  // and so the union, on the left).
  std::vector<arcs::TrigConstraint> cons;
  for (std::size_t k = 0; k < discs.size(); ++k) {
    const Circle3 C = make_circle(discs[k].centre, nu, discs[k].radius);
    cons.clear();
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d p = P[e], q = P[(e + 1) % 3];
      const Eigen::Vector3d m = nu.cross(q - p);  // inward normal of edge p → q
      cons.push_back({C.radius * m.dot(C.e1), C.radius * m.dot(C.e2), -m.dot(C.centre - p), -1 - e});
    }
    for (std::size_t j = 0; j < discs.size(); ++j)
      if (j != k) cons.push_back(arcs::outside_ball(C, owner[j], int(j)));
    for (const arcs::KeptArc& ka : arcs::kept_arcs(cons)) {
      const Eigen::Vector3d u0 = std::cos(ka.t0) * C.e1 + std::sin(ka.t0) * C.e2;
      const Eigen::Vector3d u1 = std::cos(ka.t1) * C.e1 + std::sin(ka.t1) * C.e2;
      twice_area += C.radius * nu.dot((C.centre - a).cross(u1 - u0)) + C.radius * C.radius * (ka.t1 - ka.t0);
    }
  }
  // Edge pieces inside the union: x = p + s(q − p), s ∈ [0, 1]; ν·((x − a) × dx) = ν·((p − a) × (q − p)) ds.
  std::vector<std::pair<double, double>> in;
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector3d p = P[e], q = P[(e + 1) % 3], d = q - p;
    const double w = nu.dot((p - a).cross(d));
    if (w == 0) continue;  // the edges from a: the integrand vanishes
    in.clear();
    const double dd = d.squaredNorm();
    for (const Sphere& s : discs) {
      // |p + s d − c|² ≤ ρ²: dd s² + 2 s d·f + |f|² − ρ² ≤ 0 with f = p − c.
      const Eigen::Vector3d f = p - s.centre;
      const double B = d.dot(f), Cq = f.squaredNorm() - s.radius * s.radius;
      const double disc = B * B - dd * Cq;
      if (!(disc > 0)) continue;
      const double sq = std::sqrt(disc);
      // Roots without cancellation: s1 s2 = Cq / dd.
      const double qq = -(B + std::copysign(sq, B));
      double s1 = qq / dd, s2 = qq != 0 ? Cq / qq : -s1;
      if (s1 > s2) std::swap(s1, s2);
      const double lo = std::max(0.0, s1), hi = std::min(1.0, s2);
      if (hi > lo) in.emplace_back(lo, hi);
    }
    std::sort(in.begin(), in.end());
    double length = 0, end = -1;
    for (const auto& [lo, hi] : in) {
      if (lo > end) {
        length += hi - lo;
        end = hi;
      } else if (hi > end) {
        length += hi - end;
        end = hi;
      }
    }
    twice_area += w * length;
  }
  return 0.5 * twice_area;
}

}  // namespace qsphere
