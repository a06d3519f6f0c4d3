// A crease-conforming triangle mesh of a particle's outer surface: each patch is triangulated on
// its own subsphere (constrained Delaunay in a stereographic chart, CGAL), crease arcs are shared
// chains of edges whose vertices lie on both subspheres, corners are vertices. Plain arrays here;
// CGAL stays inside the .cpp files. Particle frame and length unit. Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/union/outer_surface.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/union/particle_geometry.hpp"

namespace qsphere {

enum class MeshVertexKind : std::uint8_t { Interior, Crease, Corner };

/// A mesh edge lying on a crease arc: its vertices a, b sit at parameters ta, tb of circle `arc`
/// (an index into TriangleMesh::circles), so quadrature can follow the true curved boundary.
struct CurvedEdge {
  int a = -1, b = -1, circle = -1;
  double ta = 0, tb = 0;
};

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<MeshVertexKind> kind;                   ///< per vertex
  std::vector<std::array<std::uint32_t, 3>> spheres;  ///< per vertex: subspheres it lies on
  std::vector<std::array<int, 3>> triangles;          ///< counter-clockwise seen from outside
  std::vector<std::uint32_t> triangle_sphere;         ///< the subsphere each triangle lies on
  std::vector<Circle3> circles;                        ///< crease circles of curved edges
  std::vector<CurvedEdge> curved_edges;
  /// Meshes of the union (mesh_union) only, else empty: each triangle's closed shell, and per
  /// shell whether it is a cavity's wall (facing into the cavity) rather than a piece's outside.
  std::vector<std::uint32_t> triangle_shell;
  std::vector<bool> shell_cavity;
};

struct MeshOptions {
  double tolerance = 1e-3;  ///< bound on the chord error (triangle to surface distance), /R
};

/// Meshes the outer surface (g.surface(), in the particle's unit). Throws GeometryError when the
/// outer boundary is not a closed radial graph (holes, cliffs, overhangs), which has no closed
/// mesh of this kind; InputError ("MeshOptions") for a tolerance outside (0, 0.1).
TriangleMesh mesh_outer_surface(const ParticleGeometry& g, const MeshOptions& options = {});
/// One-off form.
TriangleMesh mesh_outer_surface(const Particle& p, const MeshOptions& options = {});

/// Meshes the whole boundary of the union of the subspheres, for any clump (union_surface): one
/// closed shell per piece's outer boundary and per enclosed cavity (flagged in shell_cavity;
/// its triangles face into the cavity, out of the solid), crease-conforming as
/// mesh_outer_surface, vertices on the true surface. In the particle's unit; tolerance /R.
TriangleMesh mesh_union(const Particle& p, const MeshOptions& options = {});

/// The uniform "flat" mesh of the accuracy benchmark: an icosphere of `level` whose vertices are
/// moved radially onto the surface (ρ(u)·u, exact ρ), not conforming to creases.
TriangleMesh radial_icosphere_mesh(const Particle& p, int level);

/// The crease edges of `m`: each mesh edge whose two triangles lie on different subspheres, as a
/// vertex pair (lower index first), in ascending order. For a closed mesh they form the crease
/// circles' arcs between corners.
std::vector<std::array<int, 2>> crease_edges(const TriangleMesh& m);

}  // namespace qsphere
