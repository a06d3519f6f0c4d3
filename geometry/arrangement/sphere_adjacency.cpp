// Which balls the arrangements must clip against: the regular (weighted Delaunay) triangulation of
// the balls, CGAL's exact predicates deciding the power diagram. Particle frame and unit.
// Thread-safety: pure function.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Hidden_point_memory_policy.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>

#include "geometry/base/error.hpp"
#include "geometry/arrangement/sphere_adjacency.hpp"

namespace qsphere {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using PowerVb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel, CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
using PowerCb = CGAL::Regular_triangulation_cell_base_3<Kernel, CGAL::Triangulation_cell_base_3<Kernel>, CGAL::Discard_hidden_points>;
using PowerTds = CGAL::Triangulation_data_structure_3<PowerVb, PowerCb>;
using PowerTriangulation = CGAL::Regular_triangulation_3<Kernel, PowerTds>;

}  // namespace

SphereAdjacency sphere_adjacency(const std::vector<Sphere>& s, const std::string& source) {
  const std::size_t n = s.size();
  SphereAdjacency out;
  out.buried.assign(n, false);
  out.merged.assign(n, false);
  out.neighbours.resize(n);
  // Weights r²: the power of x is |x − X|² − r², and the cell of ball k holds exactly the points
  // of its sphere outside every other ball. A hidden ball (empty cell) is covered by the union
  // and its removal leaves every other cell as it is. A ball inside another (or a near-duplicate)
  // may still have a cell, and that cell can stand between two balls whose creases it does not
  // cut (it covers no point of its container's sphere): their facet, and the balls bounding it,
  // are those of the diagram without it. So the buried balls are taken out and the diagram is
  // built again, until a build buries no vertex (burial is monotone: at most a few rounds).
  std::vector<std::uint32_t> alive(n);
  for (std::uint32_t k = 0; k < n; ++k) alive[k] = k;
  std::vector<std::vector<std::uint32_t>> cand(n);
  for (;;) {
    std::vector<std::pair<Kernel::Weighted_point_3, std::uint32_t>> pts;
    pts.reserve(alive.size());
    for (std::uint32_t k : alive)
      pts.emplace_back(Kernel::Weighted_point_3(Kernel::Point_3(s[k].centre.x(), s[k].centre.y(), s[k].centre.z()),
                                                s[k].radius * s[k].radius),
                       k);
    const PowerTriangulation rt(pts.begin(), pts.end());
    std::vector<bool> present(n, false);
    for (auto v : rt.finite_vertex_handles()) present[v->info()] = true;
    for (std::uint32_t k : alive) out.buried[k] = !present[k];
    // Overlapping power neighbours: on sphere k, the part outside every other ball is the part
    // outside these (the cell's facets are its only constraints there).
    for (auto& c : cand) c.clear();
    out.power_edges = 0;
    bool buried_vertex = false;
    for (auto e : rt.finite_edges()) {
      const std::uint32_t i = e.first->vertex(e.second)->info(), j = e.first->vertex(e.third)->info();
      const double d = (s[i].centre - s[j].centre).norm();
      if (!(d < s[i].radius + s[j].radius)) continue;  // apart or externally tangent: no common surface
      if (++out.power_edges > kMaxOverlappingPairs)
        throw pair_bound_error(source, n, "overlap as power neighbours",
                               "the exact arrangement and the deepest point (8 bytes a pair)",
                               "rho along given directions still works");
      cand[i].push_back(j);
      cand[j].push_back(i);
      if (near_duplicate_balls(s[i], s[j], d)) {  // merged into the lower index
        const std::uint32_t later = std::max(i, j);
        buried_vertex = buried_vertex || !out.buried[later];
        out.buried[later] = out.merged[later] = true;
        continue;
      }
      // Inside a ball, buried or not (containment is transitive): a nested chain goes in one round.
      for (const auto& [in, outer] : {std::pair{i, j}, std::pair{j, i}})
        if (!out.buried[in] && ball_inside(s[in], s[outer], d)) out.buried[in] = buried_vertex = true;
    }
    if (!buried_vertex) break;
    std::vector<std::uint32_t> next;
    for (std::uint32_t k : alive)
      if (!out.buried[k]) next.push_back(k);
    alive.swap(next);
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    if (out.buried[k]) continue;
    auto& a = out.neighbours[k];
    for (std::uint32_t l : cand[k]) {
      if (out.buried[l]) continue;
      const double d = (s[k].centre - s[l].centre).norm();
      if (surfaces_cross(s[k], s[l], d)) a.push_back(l);
    }
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  // Crossing is symmetric but rounding of the two tests need not be: make the lists so.
  // (An extra ball in a list clips only points inside the union: the lists stay exact.)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> missing;
  for (std::uint32_t k = 0; k < n; ++k)
    for (std::uint32_t l : out.neighbours[k])
      if (!std::binary_search(out.neighbours[l].begin(), out.neighbours[l].end(), k)) missing.emplace_back(l, k);
  for (const auto& [l, k] : missing) out.neighbours[l].push_back(k);
  for (auto& a : out.neighbours) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return out;
}

}  // namespace qsphere
