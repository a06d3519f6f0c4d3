// The outer surface of a multi-sphere particle as an exact arrangement: one spherical patch per
// subsphere that is outermost somewhere, bounded by arcs of creases (circles where two subsphere
// surfaces meet) and of silhouettes (a subsphere's rim seen from O), meeting at vertices.
// Particle frame and length unit. Thread-safety: pure function; the result is an immutable value.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/arrangement/patch_arrangement.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere {

/// The radial outer surface as a sphere-patch arrangement (the first builder of one): patch k
/// lies on subsphere k (pole X̂_k, or +z for a centred subsphere), bounded by crease arcs (left:
/// the lower index) and silhouette arcs; vertices are corners of three subsphere surfaces, or
/// where a crease of spheres[0], spheres[1] meets the silhouette of spheres[0] (spheres[2] =
/// kNoSphere). Buried: contributes nothing (sphere_adjacency: an empty power cell, inside a
/// neighbour, or a later near-duplicate); Covered: never outermost.
struct OuterSurface : PatchArrangement {
  Particle particle;
  /// per subsphere: surface-crossing unburied power neighbours (sphere_adjacency): on sphere k the
  /// part outside every other ball is the part outside these
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::size_t exposed_silhouette_arcs = 0;  ///< > 0: the boundary has cliffs or holes
  /// Crease arcs outside every other subsphere that face O on exactly one of their two spheres:
  /// the union's boundary folds back under itself there (an overhang hidden from O).
  std::size_t overhang_crease_arcs = 0;
  std::size_t merged_near_duplicates = 0;  ///< subspheres merged into a near-identical one
  /// True for union_surface: the whole boundary of the union (no silhouettes, no facing test).
  bool union_boundary = false;
};

/// Builds the arrangement. Each crease arc is decided once for its pair of subspheres (a sub-arc
/// is kept where it lies outside every other subsphere and faces away from O on both), so
/// neighbouring patches share arcs and vertices exactly. Corners are computed once per triple;
/// each patch's antipole flag is decided by the winding of its boundary (decide_antipoles).
/// Assumes general position (no four surfaces through one point); near-degenerate input still
/// gives a valid but possibly slightly perturbed arrangement.
OuterSurface outer_surface(const Particle& p);

/// The whole boundary of the union of the subspheres, for any clump (not only radial graphs):
/// patch k is the part of subsphere k's surface outside every other ball, bounded by the crease
/// arcs outside every other ball, the same arcs and vertices outer_surface keeps where both
/// exist. Its closed components are the outer boundary and one per enclosed cavity. Each patch's
/// pole is chosen to keep clear of its circles, not X̂_k: integrands that assume the radial pole
/// (the depth statistics' meridian grading, bands) do not apply; the mass integrands do.
OuterSurface union_surface(const Particle& p);

/// One subsphere's move, `from` → `to`: in a particle that was free of exposed silhouettes and
/// folds before it, only the region `from` covered and `to` does not can have gained any.
struct MovedBall {
  Sphere from, to;
};

/// Whether any part of the silhouette of sphere k (its rim seen from O) lies outside every ball in
/// `others`, i.e. is exposed as a cliff or the edge of a hole. False for a sphere containing O
/// (it has no silhouette). Exact up to rounding; cost O(|others|²). Used for local checks.
/// With `moved`, only the part of the silhouette that the moved ball covered before and does not
/// cover now is examined: the rest was decided before the move.
bool silhouette_exposed(const Sphere& k, const std::vector<const Sphere*>& others,
                        const MovedBall* moved = nullptr);

/// Whether the crease of a and b, where outside every ball in `others`, faces O on exactly one of
/// them somewhere (an overhang). Exact up to rounding; O(|others|²). Used for local checks.
/// With `moved`, only the part of the crease the moved ball uncovered (as for silhouette_exposed).
bool crease_folds(const Sphere& a, const Sphere& b, const std::vector<const Sphere*>& others,
                  const MovedBall* moved = nullptr);

/// The side test of a point p_body on the surface of `sphere`: outside every other unburied
/// subsphere and on the half of its sphere facing away from O.
bool on_patch(const OuterSurface& s, std::uint32_t sphere, const Eigen::Vector3d& p_body);

/// What makes the outer boundary fail to be a closed radial graph, found exactly (exposed
/// silhouettes, overhanging crease arcs) and, when those find nothing, cross-checked by probing
/// `probes` points per patch with the exact caster (a patch point with another subsphere
/// reaching farther out).
struct RadialGraphReport {
  bool radial_graph = true;
  std::size_t exposed_silhouette_arcs = 0;
  std::size_t overhang_crease_arcs = 0;
  std::size_t pocket_probes = 0;  ///< probe points found below the outer surface
  std::size_t probes = 0;
  /// A subsphere whose surface passes through O (within 1e-12 R) while no other contains O:
  /// rays from O leave it at O itself, so ρ reaches 0 on a great circle and beyond it there may
  /// be a hole its (degenerate) silhouette cannot show. Refused; −1 when there is none.
  std::int64_t surface_through_o = -1;
  std::string summary() const;
};
RadialGraphReport check_radial_graph(const OuterSurface& s, const RayCaster& caster,
                                     int probes_per_patch = 64);

}  // namespace qsphere
