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

#include "geometry/outer_surface.hpp"
#include "geometry/particle.hpp"
#include "geometry/particle_geometry.hpp"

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
/// One-off form.
MeshReport check_mesh(const TriangleMesh& m, const Particle& p);

/// The same checks for a mesh of the union (mesh_union): max_vertex_error is each vertex's
/// distance to its subsphere(s) or its depth inside any other ball, whichever is larger; outward
/// means every shell faces out of the solid (outer shells enclose positive volume, cavity walls
/// negative) and the shells are those union_properties finds (as many pieces and cavities).
MeshReport check_union_mesh(const TriangleMesh& m, const Particle& p);

/// The crease edges of `m`: each mesh edge whose two triangles lie on different subspheres, as a
/// vertex pair (lower index first), in ascending order. For a closed mesh they form the crease
/// circles' arcs between corners.
std::vector<std::array<int, 2>> crease_edges(const TriangleMesh& m);

/// The mesh format of the file `path` by its extension, lower-cased ("off", "obj", "ply", "stl",
/// "vtp"); InputError naming the file for any other, before anything is computed.
std::string mesh_file_extension(const std::string& path);

/// File formats by extension: off, obj, ply (ASCII), stl (ASCII) through CGAL, coordinates with
/// 17 significant digits; vtp (VTK XML PolyData) written here, its arrays zlib-compressed inline
/// binary (vtk_binary.hpp), or ASCII with `ascii`. Returns the file text. Throws InputError for
/// an unknown extension.
std::string mesh_to_string(const TriangleMesh& m, const std::string& extension, bool ascii = false);

}  // namespace qsphere
