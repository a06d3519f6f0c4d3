// Checks of a triangle mesh against its particle: CGAL's closedness, 2-manifold, outward and
// self-intersection tests, area, volume and the distances to the true surface. Plain types here;
// CGAL stays inside the .cpp. Particle frame and length unit. Thread-safety: pure functions.
#pragma once

#include <cstddef>

#include "geometry/mesh/surface_mesh.hpp"

namespace qsphere {

/// Checks of a mesh against its particle: CGAL's closedness, validity (2-manifold), outward
/// orientation and self-intersection tests, its area and enclosed volume, and the distances of
/// its vertices (all, crease vertices to both subspheres) and triangles to the true surface.
struct MeshReport {
  std::size_t vertices = 0, triangles = 0, crease_vertices = 0, corners = 0;
  bool closed = false, manifold = false, outward = false, self_intersecting = true;
  double area = 0, volume = 0;             ///< of the flat-triangle mesh
  double max_vertex_error = 0;             ///< max |ρ(v̂) − |v||, vertices off the outer surface
  double max_crease_error = 0;             ///< max distance of crease vertices to either subsphere
  double max_chord_error = 0;              ///< max distance from a triangle to its subsphere
};
MeshReport check_mesh(const TriangleMesh& m, const ParticleGeometry& g);

/// Whether any two of the triangles intersect other than along an edge or at a vertex they share
/// (CGAL's exact predicates). The triangles must form a 2-manifold (each edge in at most two).
bool triangles_self_intersect(const std::vector<Eigen::Vector3d>& vertices,
                              const std::vector<std::array<std::uint32_t, 3>>& triangles);
/// One-off form.
MeshReport check_mesh(const TriangleMesh& m, const Particle& p);

/// The same checks for a mesh of the union (mesh_union): max_vertex_error is each vertex's
/// distance to its subsphere(s) or its depth inside any other ball, whichever is larger; outward
/// means every shell faces out of the solid (outer shells enclose positive volume, cavity walls
/// negative) and the shells are those union_properties finds (as many pieces and cavities).
MeshReport check_union_mesh(const TriangleMesh& m, const Particle& p);

}  // namespace qsphere
