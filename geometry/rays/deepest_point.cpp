// Deepest-point search over corners, crease circles and interior minima. Particle frame and unit.
// Thread-safety: pure function.
#include "geometry/rays/deepest_point.hpp"

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace qsphere {

namespace {

struct Candidate {
  Eigen::Vector3d dir;
  std::array<std::uint32_t, 3> spheres;
};

void push_point(std::vector<Candidate>& out, const Eigen::Vector3d& p,
                std::array<std::uint32_t, 3> ids) {
  const double n = p.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return;
  out.push_back({p / n, ids});
}

// Point of the crease circle of spheres a and b nearest O.
void crease_candidate(const Sphere& a, const Sphere& b, std::array<std::uint32_t, 3> ids,
                      std::vector<Candidate>& out) {
  const auto c = crease_circle(a, b);
  if (!c) return;
  Eigen::Vector3d w = -c->centre + c->centre.dot(c->axis) * c->axis;  // towards O, in the plane
  if (w.norm() <= 1e-15 * (c->centre.norm() + c->radius)) w = c->e1;  // axis through O: all nearest
  push_point(out, c->centre + c->radius * w.normalized(), ids);
}

// The two points common to three sphere surfaces, when they exist.
void corner_candidates(const Sphere& s1, const Sphere& s2, const Sphere& s3,
                       std::array<std::uint32_t, 3> ids, std::vector<Candidate>& out) {
  Eigen::Vector3d pts[2];
  if (triple_points(s1, s2, s3, pts) == 0) return;
  push_point(out, pts[0], ids);
  push_point(out, pts[1], ids);
}

}  // namespace

DeepestPoint deepest_point(const RayCaster& caster) {
  const auto& s = caster.particle().spheres;
  std::vector<Candidate> cand;
  for (std::uint32_t k = 0; k < s.size(); ++k) {
    const double c = s[k].centre.norm();
    if (c < s[k].radius)  // sphere contains O: ρ_k has an interior minimum at −X̂_k
      push_point(cand, c > 0.0 ? Eigen::Vector3d(-s[k].centre) : Eigen::Vector3d::UnitZ(),
                 {k, kNoSphere, kNoSphere});
  }
  require_overlap_bound(s, "particle");  // every candidate is cast: rays through dense overlap are slow
  const auto adj = sphere_adjacency(s, "particle").neighbours;
  std::vector<arcs::TrigConstraint> cons;
  for (std::uint32_t a = 0; a < s.size(); ++a) {
    for (std::uint32_t b : adj[a]) {
      if (b <= a) continue;
      const auto circle = crease_circle(s[a], s[b]);
      if (!circle) continue;
      // Only the parts of the crease outside every other subsphere lie on the surface: a crease
      // inside a common neighbour (most of them, when many subspheres overlap heavily) has no
      // candidate, and a corner is a candidate only where a kept arc ends on a third sphere.
      cons.clear();
      if (!arcs::common_outside(*circle, s, adj[a], adj[b], cons)) continue;
      const std::vector<arcs::KeptArc> kept = arcs::kept_arcs(cons);
      if (kept.empty()) continue;
      crease_candidate(s[a], s[b], {a, b, kNoSphere}, cand);
      for (const arcs::KeptArc& k : kept)
        for (const int id : {k.id0, k.id1})
          if (id >= 0 && std::uint32_t(id) > b) corner_candidates(s[a], s[b], s[id], {a, b, std::uint32_t(id)}, cand);
    }
  }
  DeepestPoint best;
  best.candidates = cand.size();
  if (cand.empty()) {
    // A single sphere not containing O (or spheres that never meet): ρ is largest on its axis and
    // smallest at the rim of its visible cap, which borders a hole; z_max is not attained there.
    best.z = -INFINITY;
    return best;
  }
  std::vector<Eigen::Vector3d> dirs(cand.size());
  for (std::size_t i = 0; i < cand.size(); ++i) dirs[i] = cand[i].dir;
  std::vector<double> rho(cand.size());
  caster.cast(dirs, rho);
  const double R = caster.particle().enveloping_radius;
  best.z = -INFINITY;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    if (std::isnan(rho[i])) continue;
    const double z = R - rho[i];
    if (z > best.z) {
      best.z = z;
      best.direction = cand[i].dir;
      best.spheres = cand[i].spheres;
    }
  }
  return best;
}

}  // namespace qsphere
