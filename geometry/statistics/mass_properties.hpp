// Exact mass properties of a multi-sphere particle: of its solid under the outer surface, of the
// union of its subspheres (any clump: pieces, cavities, shells), and of the enveloping sphere the
// paper assumes. Inputs in the particle's unit, unit density, results in the particle's unit.
// Thread-safety: pure functions (TBB inside, deterministic reductions).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/union/particle_geometry.hpp"

namespace qsphere {

/// Mass properties of the particle solid (the star-shaped region under the outer surface,
/// including any core the subspheres enclose), unit density, in the particle's length unit:
/// V = ⅓∮ p·n dA, first moment ¼∮(p·n) p dA, second moment ⅕∮(p·n) p pᵀ dA over the outer surface.
struct MassProperties {
  double volume = 0, area = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centroid, ×density → kg·m²
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();  ///< ascending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: principal axes (right-handed)
  double volume_error = 0;  ///< estimated bound on |volume − exact|
  RadialGraphReport graph;
};

/// Exact mass properties with integrals converged to `tol` (relative to R-normalised values), in
/// the particle's unit.
MassProperties mass_properties(const ParticleGeometry& g, double tol = 1e-12);
/// One-off form.
MassProperties mass_properties(const Particle& p, double tol = 1e-12);

/// The exact mass properties of the union of the subspheres of any clump (not only radial
/// graphs), from its whole boundary (union_surface): enclosed cavities are empty (the reference
/// particle's core is one), so for a radial graph mass_properties − union_mass_properties is the
/// cavities' share. Unit density, the particle's length unit; `graph` is not set.
MassProperties union_mass_properties(const Particle& p, double tol = 1e-12);

/// One closed shell of the union's boundary: the outer boundary of a piece of the clump
/// (volume > 0) or the wall of an enclosed cavity (cavity; volume, area and centroid then of the
/// cavity itself). The particle's unit.
struct UnionShell {
  bool cavity = false;
  double volume = 0, area = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::size_t faces = 0;
  /// For an outer shell inside another piece's cavity (a piece floating in a cavity): that
  /// cavity's index in `shells`; −1 otherwise.
  std::int64_t inside_cavity = -1;
};

/// The union of any clump with its shells: `union_body` with cavities empty (what LIGGGHTS'
/// Monte Carlo and Yade's voxels estimate), `filled` with every enclosed cavity filled (the solid
/// a DEM code should give the clump when its interior is material; for a radial graph the solid
/// mass_properties integrates, the paper's reading), and each shell. Unit density, the particle's
/// unit; `graph` not set.
struct UnionProperties {
  MassProperties union_body, filled;
  std::vector<UnionShell> shells;
  std::size_t pieces = 0, cavities = 0;
  double cavity_volume = 0;        ///< filled.volume − union_body.volume
  std::size_t degenerate_loops = 0;  ///< see UnionFaces: 0 in general position
};

/// Exact union, filled solid and shells of any clump (union_surface split by union_faces). A
/// piece floating in another's cavity is found by the parity of a ray's crossings with the
/// cavity's wall (O(N · neighbours) per piece, only when there are cavities and several pieces).
UnionProperties union_properties(const Particle& p, double tol = 1e-12);

/// The mass properties of any clump: `solid` is the radial solid (mass_properties, the region
/// under the outer surface) when the outer boundary is a closed radial graph from O, else the
/// union with its cavities filled (union_properties' `filled`): the same body where both apply,
/// so every clump has a solid. `union_body` holds the union and its shells either way.
struct ClumpProperties {
  MassProperties solid;
  UnionProperties union_body;
  bool solid_is_radial = true;  ///< which of the two `solid` is
};
ClumpProperties clump_properties(const ParticleGeometry& g, double tol = 1e-12);

/// The enveloping sphere's values the paper assumes: V = 4/3 πR³, A = 4πR², I = 2/5 V R² · 1.
MassProperties enveloping_sphere_properties(double R);

/// The mass properties a particle file carries for the real shape it was fitted to
/// (meta.shape_mass, written by `qsphere fit`: the mesh or voxel solid's exact volume, area,
/// centroid about O and inertia about that centroid, unit density, the particle's unit and
/// frame), with its principal moments and axes; nullopt when the file carries none. InputError
/// naming `source` and the entry for values that are not a solid's: missing or non-finite, a
/// volume or area ≤ 0, an inertia not symmetric, or whose principal moments are not positive or
/// break the triangle inequality (I1 ≤ I2 + I3). Lengths: the particle's, so a particle that is
/// normalised divides them by R (volume R³, centroid R, inertia R⁵).
std::optional<MassProperties> carried_shape_mass(const nlohmann::json& meta, const std::string& source);

}  // namespace qsphere
