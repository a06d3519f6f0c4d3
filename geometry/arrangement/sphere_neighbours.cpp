// Sweep-and-prune over x for overlapping balls. Particle frame and unit. Thread-safety: pure.
#include "geometry/arrangement/sphere_neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere {

namespace {
// Calls f(i, j) for every pair of balls that overlap or touch (d ≤ R_i + R_j), i ≠ j, once;
// stops early when f returns false.
template <class F>
void for_overlapping_pairs(const std::vector<Sphere>& s, F f) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double la = s[a].centre.x() - s[a].radius, lb = s[b].centre.x() - s[b].radius;
    return la < lb || (la == lb && a < b);
  });
  for (std::size_t ii = 0; ii < n; ++ii) {
    const std::uint32_t i = order[ii];
    const double hi = s[i].centre.x() + s[i].radius;
    for (std::size_t jj = ii + 1; jj < n; ++jj) {
      const std::uint32_t j = order[jj];
      if (s[j].centre.x() - s[j].radius > hi) break;
      if ((s[i].centre - s[j].centre).norm() <= s[i].radius + s[j].radius && !f(i, j)) return;
    }
  }
}
}  // namespace

void require_overlap_bound(const std::vector<Sphere>& s, const std::string& source) {
  std::size_t pairs = 0;
  for_overlapping_pairs(s, [&](std::uint32_t, std::uint32_t) { return ++pairs <= kMaxOverlappingPairs; });
  if (pairs > kMaxOverlappingPairs)
    throw pair_bound_error(source, s.size(), "overlap",
                           "the ray-cast checks and the deepest point (a ray meets thousands of balls)",
                           "mass properties and rho along given directions still work");
}

std::vector<bool> union_boundary_spheres(const std::vector<Sphere>& s) {
  SphereAdjacency adjacency;
  try {
    adjacency = sphere_adjacency(s);
  } catch (const GeometryError&) {
    return std::vector<bool>(s.size(), true);
  }
  const auto& adj = adjacency.neighbours;
  std::vector<bool> on(s.size(), false);
  std::vector<arcs::TrigConstraint> cons;
  for (std::uint32_t a = 0; a < s.size(); ++a) {
    if (adjacency.buried[a]) continue;
    // No crossing surface: the whole sphere is boundary, unless a neighbour contains it (then
    // it is buried). Otherwise some part is boundary iff the boundary of that part, made of
    // crease arcs, exists: a crease with a kept arc.
    if (adj[a].empty()) on[a] = true;
    for (std::uint32_t b : adj[a]) {
      if (on[a] && on[b]) continue;
      const auto circle = crease_circle(s[a], s[b]);
      if (!circle) continue;
      cons.clear();
      if (!arcs::common_outside(*circle, s, adj[a], adj[b], cons) || arcs::kept_arcs(cons).empty()) continue;
      on[a] = on[b] = true;
    }
  }
  return on;
}

std::vector<bool> buried_spheres(const std::vector<Sphere>& s) {
  std::vector<bool> buried(s.size(), false);
  for_overlapping_pairs(s, [&](std::uint32_t i, std::uint32_t j) {
    const double d = (s[i].centre - s[j].centre).norm();
    if (near_duplicate_balls(s[i], s[j], d)) {  // the later one merges
      buried[std::max(i, j)] = true;
      return true;
    }
    if (ball_inside(s[i], s[j], d)) buried[i] = true;
    if (ball_inside(s[j], s[i], d)) buried[j] = true;
    return true;
  });
  return buried;
}

std::vector<std::vector<std::uint32_t>> surface_neighbours(const std::vector<Sphere>& s,
                                                           const std::vector<bool>& buried) {
  std::vector<std::vector<std::uint32_t>> adj(s.size());
  for_overlapping_pairs(s, [&](std::uint32_t i, std::uint32_t j) {
    if (buried[i] || buried[j]) return true;
    const double d = (s[i].centre - s[j].centre).norm();
    if (surfaces_cross(s[i], s[j], d)) {
      adj[i].push_back(j);
      adj[j].push_back(i);
    }
    return true;
  });
  for (auto& a : adj) std::sort(a.begin(), a.end());
  return adj;
}

}  // namespace qsphere
