// A solid bounded by a closed triangle mesh that another tool wrote (the shapes `fit` starts
// from): the polygons as read, the rules that make them a solid's boundary, and the solid's
// exact mass properties. Lengths in the file's unit, the file's frame. Thread-safety: plain
// values and pure functions.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "geometry/base/error.hpp"

namespace qsphere {

/// Polygons as a file lists them: vertex positions and, per face, its vertex indices in the
/// file's order (0-based). `face_entry[f]` names face f in messages ("facet 12", "face 3").
struct PolygonSoup {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<std::uint32_t>> faces;
  std::vector<std::string> face_entry;
};

/// The boundary of a solid as triangles counter-clockwise seen from outside: from a mesh file a
/// closed, oriented 2-manifold without self-intersections (make_solid_mesh); from a voxel image
/// a closed oriented surface with T-junctions and edges where voxels touch (voxel_solid_mesh).
/// Both are what the overlap, the mass properties and the inside tests need: every point off
/// the surface is enclosed 0 or 1 times.
struct SolidMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t components = 0;        ///< connected pieces (of the boundary; of a voxel solid, its pieces)
  std::size_t cavities = 0;          ///< enclosed empty pieces (a voxel solid's pores; a mesh has none)
  std::vector<std::string> repairs;  ///< each repair that was applied, worded for the user
};

/// Refuses (InputError(source, entry, …), `what` the mesh or image in the message) a solid whose
/// box `lo`–`hi` spans less than 1e-60 or reaches beyond 1e60 from the origin (its volume and
/// inertia would under- or overflow), or spans less than 1e-9 of its distance from the origin
/// (rounding would blur its shape).
/// (Inline: the readers' fuzz targets link it without the mesh checks.)
inline void check_solid_extent(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& source, const std::string& entry,
                               const char* what) {
  // Volumes and inertia go as size³ and size⁵: outside [1e-60, 1e60] they under- or overflow.
  // And a solid far from the origin for its size keeps too few bits of its shape (double
  // resolves 2e-16 of the distance: a span under 1e-9 of it is refused).
  const double size = (hi - lo).maxCoeff(), far = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  char b[200];
  if (!(size >= 1e-60 && far <= 1e60)) {
    std::snprintf(b, sizeof b, "the %s spans %.3g and reaches %.3g from the origin: sizes from 1e-60 to 1e60 are supported (rescale the file)",
                  what, size, far);
    throw InputError(source, entry, b);
  }
  if (size < 1e-9 * far) {
    std::snprintf(b, sizeof b, "the %s spans %.3g at %.3g from the origin: rounding would blur it (shift it nearer the origin)", what,
                  size, far);
    throw InputError(source, entry, b);
  }
}

/// Makes `soup` a solid's boundary, or throws InputError(source, entry, rule) at the first rule
/// broken. Repairs, each stated in SolidMesh::repairs: vertices at bit-identical positions become
/// one (STL lists each facet's corners apart; other writers split vertices at texture seams);
/// vertices no face uses are dropped; a polygon of k > 3 vertices becomes a fan of k − 2
/// triangles from its first vertex (exact for a planar convex polygon; the rules below are then
/// checked on the triangles); a boundary whose every piece faces inwards is reversed. Refused:
/// a coordinate that is not finite; an index out of range; a face with fewer than 3 vertices, a
/// repeated vertex or zero area; an edge of one face (open) or of more than two (non-manifold);
/// two faces traversing an edge the same way (inconsistent orientation); a vertex whose faces
/// form more than one fan (non-manifold vertex); a piece enclosing negative volume while another
/// encloses positive (a cavity or a piece facing inwards: not supported); crossing faces.
SolidMesh make_solid_mesh(const PolygonSoup& soup, const std::string& source);

/// The solid of a mesh file (read_polygon_soup, then make_solid_mesh): InputError naming the file.
SolidMesh read_solid_mesh(const std::string& path);

/// Whether p lies inside the solid: the winding number of its boundary about p (Σ solid angles /
/// 4π, an integer away from the surface) rounded; O(triangles).
bool inside_solid(const SolidMesh& m, const Eigen::Vector3d& p);

/// Volume, centroid and inertia of the solid at unit density, by the divergence theorem over
/// its triangles (tetrahedra from a reference point at the bounding box's centre): exact
/// polynomial integrals, so the values are those of the polyhedron to rounding.
struct SolidMassProperties {
  double volume = 0;                                      ///< unit³
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();     ///< unit
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< about the centroid, unit⁵ (× density)
  /// Bound on the rounding error of `volume`: 8 ε Σ ‖a‖‖b‖‖c‖/6 over the triangles (a, b, c
  /// relative to the reference point: the triple product rounds within a few ε of that, not of
  /// the tetrahedron's own volume, which a sliver makes small), the sum compensated.
  double volume_error = 0;
};
SolidMassProperties solid_mass_properties(const SolidMesh& m);

}  // namespace qsphere
