// Ties of two subspheres' support along a circle of directions, shared by the owner regions and
// their statistics (support.cpp, support_statistics.cpp). Internal to geometry/statistics.
// Normalised units (R = 1). Thread-safety: pure inline functions.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"
#include "geometry/model/particle.hpp"

namespace qsphere::support_ties {

using arcs::KeptArc;
using arcs::kept_arcs;
using arcs::kNoBreak;
using arcs::TrigConstraint;
using patch::ArcPoint;
using patch::Frame;
using patch::kPi;

// k's support minus l's along circle c: ≥ 0 where k is not beaten by l.
inline TrigConstraint beats(const Circle3& c, const Sphere& k, const Sphere& l, int id) {
  const Eigen::Vector3d w = k.centre - l.centre;
  return {c.radius * w.dot(c.e1), c.radius * w.dot(c.e2), (l.radius - k.radius) - w.dot(c.centre), id};
}

// Smallest c·d(t) over t ∈ [t0, t1] on circle q: at an end or at the stationary point.
inline double min_dot_on_arc(const Circle3& q, double t0, double t1, const Eigen::Vector3d& c) {
  const double base = c.dot(q.centre), A = q.radius * c.dot(q.e1), B = q.radius * c.dot(q.e2);
  auto at = [&](double t) { return base + A * std::cos(t) + B * std::sin(t); };
  double m = std::min(at(t0), at(t1));
  const double ts = std::atan2(B, A) + patch::kPi;  // where A cos t + B sin t is least
  const double u = ts - 2 * patch::kPi * std::floor((ts - t0) / (2 * patch::kPi));
  if (u <= t1) m = std::min(m, at(u));
  return m;
}

// The directions from the point p into {d : w_i·d ≥ c_i for all i}: an interval of the frame's
// azimuth φ (directions cos φ b1 + sin φ b2 at p), the whole circle, or none. A constraint not
// tight at p either holds near p or empties the wedge; a tight one keeps the half-plane its
// gradient points into (or, with a gradient along p, nothing or everything, by its sign).
struct Wedge {
  bool full = false, empty = false;
  double from = 0, to = 0;
};
inline Wedge wedge_at(const Eigen::Vector3d& p, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2,
               const std::vector<std::pair<Eigen::Vector3d, double>>& cons) {
  Wedge wd;
  std::vector<double> ang;
  for (const auto& [w, c] : cons) {
    const double g = w.dot(p) - c, tol = 1e-12 * (1 + w.norm());
    if (g < -tol) {
      wd.empty = true;
      return wd;
    }
    if (g > tol) continue;
    const Eigen::Vector3d t = w - w.dot(p) * p;  // the gradient in the tangent plane
    if (!(t.norm() > 1e-12 * w.norm())) {
      if (w.dot(p) > 0) {  // w ∥ p: g = |w|(cos ε − 1) < 0 around p
        wd.empty = true;
        return wd;
      }
      continue;  // g = |w|(1 − cos ε) > 0 around p
    }
    ang.push_back(std::atan2(t.dot(b2), t.dot(b1)));
  }
  if (ang.empty()) {
    wd.full = true;
    return wd;
  }
  // Half-planes of half-width π/2 about each angle meet iff the angles lie within an arc < π.
  std::sort(ang.begin(), ang.end());
  double gap = ang.front() + 2 * kPi - ang.back();
  std::size_t after = 0;  // the angle that follows the largest gap
  for (std::size_t i = 1; i < ang.size(); ++i)
    if (ang[i] - ang[i - 1] > gap) gap = ang[i] - ang[i - 1], after = i;
  const double span = 2 * kPi - gap;
  if (!(span < kPi)) {
    wd.empty = true;
    return wd;
  }
  const double first = ang[after], last = first + span;
  wd.from = last - 0.5 * kPi;
  wd.to = first + 0.5 * kPi;
  return wd;
}

// The constraints of region k (k beats each candidate) in the form w·d ≥ c.
inline std::vector<std::pair<Eigen::Vector3d, double>> region_constraints(const std::vector<Sphere>& s, std::uint32_t k,
                                                                   const std::vector<std::uint32_t>& cand) {
  std::vector<std::pair<Eigen::Vector3d, double>> c;
  for (std::uint32_t l : cand) c.push_back({s[k].centre - s[l].centre, s[l].radius - s[k].radius});
  return c;
}

}  // namespace qsphere::support_ties
