// A sphere-patch arrangement: regions ("patches") of carrier spheres bounded by circle arcs that
// meet at vertices, the common form of every exact surface and region qsphere integrates over.
// Builders produce it (the radial outer surface, outer_surface.hpp, is the first); one boundary
// integrator (patch_integral.hpp) integrates over any of them. Lengths in the builder's unit.
// Thread-safety: plain values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere {

/// Index value for "no patch" (and "no subsphere": the ray caster's kNoSphere is the same value).
inline constexpr std::uint32_t kNoPatch = std::numeric_limits<std::uint32_t>::max();

enum class ArcKind { Crease, Silhouette };

/// A boundary arc t ∈ [t0, t1] of `circle` (t1 > t0; t1 − t0 = 2π for a whole circle). Patch
/// `left` lies to the left walking in +t seen from outside its carrier; for a crease patch
/// `right` lies on the other side (walked in −t). A silhouette has right = kNoPatch. v0, v1
/// index the vertices, −1 for a whole circle.
struct PatchArc {
  Circle3 circle;
  double t0 = 0.0, t1 = 0.0;
  std::uint32_t left = kNoPatch, right = kNoPatch;
  ArcKind kind = ArcKind::Crease;
  int v0 = -1, v1 = -1;
};

/// A vertex where arcs meet; `spheres` names the 2–3 carriers (or subspheres) that define it
/// (unused entries kNoPatch).
struct PatchVertex {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<std::uint32_t, 3> spheres{kNoPatch, kNoPatch, kNoPatch};
};

enum class PatchState : std::uint8_t {
  Buried,   ///< its carrier contributes nothing (inside another, or a merged duplicate)
  Covered,  ///< never part of the region
  Whole,    ///< the whole carrier sphere (no boundary)
  Bounded   ///< bounded by Patch::arcs
};

/// One patch on its carrier sphere. The boundary integrals use a frame with `pole` as the polar
/// axis of the carrier's unit normals; `antipole` says whether the normal −pole lies in the patch
/// (then Green's theorem adds the integral over the whole carrier). When −pole lies on the
/// patch's boundary, [wedge_from, wedge_to] (radians, the frame's azimuth; wedge_to > wedge_from)
/// are the directions from −pole into the patch, and the term covers only that wedge.
struct Patch {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< the carrier sphere's centre
  double radius = 0.0;                               ///< and radius
  Eigen::Vector3d pole = Eigen::Vector3d::UnitZ();   ///< unit polar axis of the integration frame
  PatchState state = PatchState::Covered;
  std::vector<std::uint32_t> arcs;  ///< indices into PatchArrangement::arcs
  bool antipole = false;
  double wedge_from = 0, wedge_to = 0;
};

struct PatchArrangement {
  std::vector<PatchArc> arcs;
  std::vector<PatchVertex> vertices;
  std::vector<Patch> patches;

  bool integrable(std::uint32_t k) const {
    return patches[k].state == PatchState::Bounded || patches[k].state == PatchState::Whole;
  }
  std::size_t integrable_patches() const {
    std::size_t n = 0;
    for (std::uint32_t k = 0; k < patches.size(); ++k) n += integrable(k);
    return n;
  }
};

/// Whether the carrier point `p` of patch k lies in that patch (the builder's side test).
using PatchMembership = std::function<bool(std::uint32_t k, const Eigen::Vector3d& p)>;

/// Sets Patch::antipole of every integrable patch. The winding of the boundary about the pole,
/// ∮ dφ = 2π([pole ∈ P] − [−pole ∈ P]), decides it from the arcs themselves (a point test at
/// −pole would be ill-conditioned when an arc passes close by); the pole itself is tested with
/// `inside`, and a patch without arcs by testing −pole directly. Cost: one adaptive line integral
/// per arc. Defined in patch_integral.cpp.
void decide_antipoles(PatchArrangement& s, const PatchMembership& inside);

}  // namespace qsphere
