// The CGAL half-edge mesh of a TriangleMesh, shared by the mesh checks and the mesh files (both
// .cpp files of one unity group, so CGAL is parsed once). Internal: only geometry/mesh/*.cpp
// include it. Particle frame and unit. Thread-safety: pure function.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <vector>

#include "geometry/mesh/surface_mesh.hpp"

namespace qsphere::cgal_mesh {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

// Builds the half-edge mesh; returns false when a face cannot be added (not 2-manifold).
inline bool to_surface_mesh(const TriangleMesh& m, Mesh& sm) {
  std::vector<Mesh::Vertex_index> v;
  v.reserve(m.vertices.size());
  for (const auto& p : m.vertices) v.push_back(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  bool ok = true;
  for (const auto& t : m.triangles)
    if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == Mesh::null_face()) ok = false;
  return ok;
}


}  // namespace qsphere::cgal_mesh
