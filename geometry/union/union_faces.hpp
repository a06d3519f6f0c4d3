// The boundary of a union of balls split into faces (connected pieces of one subsphere's exposed
// surface) and closed shells (each piece's outer boundary, and one per enclosed cavity).
// Particle frame and length unit, like the union_surface it splits. Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/union/outer_surface.hpp"

namespace qsphere {

/// The faces and shells of a union_surface. Patch f of `faces` is one connected region of
/// subsphere face_sphere[f]'s exposed surface: a subsphere whose exposed part has several pieces
/// (the reference particle's subspheres face both outwards and into its core) gives several, each
/// with its own arcs and antipole term; the arcs' left/right name faces. shell[f] numbers the
/// closed shell face f belongs to (faces joined across their crease arcs), 0 … shells − 1.
struct UnionFaces {
  PatchArrangement faces;
  std::vector<std::uint32_t> face_sphere;
  std::vector<std::uint32_t> shell;
  std::size_t shells = 0;
  /// loop_sizes[f]: faces.patches[f].arcs lists its loops one after another, of these lengths.
  std::vector<std::vector<std::uint32_t>> loop_sizes;
  /// Boundary walks that did not close, or loops whose grouping was not decided cleanly (loops
  /// touching at a point: not general position). 0 for general position.
  std::size_t degenerate_loops = 0;
};

/// Splits the patches of `s` (built by union_surface) into faces and groups them into shells.
/// A patch's boundary arcs are chained into loops at their vertices; two loops bound the same
/// face iff each lies left of the other and every third loop has both on the same side, decided
/// by the sign of ∮(1 − cos θ) dφ about the tested point (the area left of the loop, less 4π when
/// the point is inside it): a margin of min(area, 4π − area), not a point test near an arc.
/// Cost: one line integral per loop pair of a subsphere with several loops.
UnionFaces union_faces(const OuterSurface& s);

/// Whether the carrier point p (on the sphere of face f) lies in face f: outside every other
/// ball and left of each of the face's loops. For points well inside a face; used to find which
/// shell a ray meets.
bool on_face(const OuterSurface& s, const UnionFaces& u, std::uint32_t f, const Eigen::Vector3d& p);

}  // namespace qsphere
