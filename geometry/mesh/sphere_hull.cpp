// Triangulation of nodes on the unit sphere by CGAL's 3D convex hull. The only CGAL use of the
// grid code, kept in this one translation unit. Thread-safety: pure function.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <map>
#include <stdexcept>

#include "geometry/mesh/sphere_hull.hpp"

namespace qsphere {

SphereGrid triangulate_sphere_nodes(std::vector<Eigen::Vector3d> nodes) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  if (nodes.size() < 4) throw std::logic_error("triangulation needs at least 4 nodes");
  std::vector<K::Point_3> pts;
  pts.reserve(nodes.size());
  for (const auto& n : nodes) pts.emplace_back(n.x(), n.y(), n.z());
  Mesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  if (hull.number_of_vertices() != nodes.size())
    throw std::logic_error("triangulation: nodes are not all extreme (not on one sphere?)");
  // Hull vertices come back in a different order: map them to input indices by exact position.
  std::map<std::array<double, 3>, int> index;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    index.emplace(std::array<double, 3>{nodes[i].x(), nodes[i].y(), nodes[i].z()}, int(i));
  SphereGrid g;
  g.nodes = std::move(nodes);
  for (auto f : hull.faces()) {
    std::array<int, 3> tri{};
    int c = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const auto& p = hull.point(v);
      tri[c++] = index.at({p.x(), p.y(), p.z()});
    }
    g.triangles.push_back(tri);
  }
  return g;
}

}  // namespace qsphere
