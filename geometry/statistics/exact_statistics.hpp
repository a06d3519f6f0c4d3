// Exact depth statistics and mass properties of a multi-sphere particle, integrated over the
// exact outer-surface arrangement rather than sampled. Each patch lies on one subsphere, so every
// integral is reduced by Green's theorem on that sphere to line integrals along its boundary arcs
// (adaptive Gauss–Kronrod) of meridian integrals from the patch's pole (Gauss–Legendre).
// Inputs in the particle's unit; depths returned /R, mass properties in the particle's unit (unit
// density unless scaled). Thread-safety: pure functions (TBB inside, deterministic reductions).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "geometry/statistics/depth_profile.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/union/particle_geometry.hpp"

namespace qsphere {

struct ExactOptions {
  double tol = 1e-10;  ///< target absolute error of z_mean /R (and of the normalised integrals)
  int bins = 30;
  std::optional<std::pair<double, double>> range;  ///< histogram range /R; default [min(0, z_min), z_max]
  bool medians = true;  ///< false: z_median is NaN, at a quarter of the cost (the rest is unchanged)
};

/// Statistics under one measure: `solid_angle` weights by dΩ (the paper's A = 4πR²), `surface`
/// by the true area of the particle surface.
struct MeasureStatistics {
  double total = 0;   ///< Ω covered (sr) or surface area /R²
  double z_mean = 0, z_median = 0, z_std = 0;
  std::vector<double> p;  ///< exact probabilities of the depth bands
  Iso25178 iso;
  double z_mean_error = 0;  ///< estimated bound on |z_mean − exact| /R
};

struct ExactProfile {
  RadialGraphReport graph;  ///< values are exact only when graph.radial_graph
  double hole_fraction = 0;  ///< 1 − Ω/4π
  double z_min = 0, z_max = 0;
  Eigen::Vector3d deepest_direction = Eigen::Vector3d::UnitZ();
  std::vector<double> edges;  ///< B + 1 bin edges /R
  MeasureStatistics solid_angle, surface;
  std::size_t patches = 0, arcs = 0, vertices = 0;
};

/// Exact profile of the particle's normalised outer surface (g.surface(), g.radial_graph()).
/// Throws InputError ("ExactOptions") for tol ≤ 0, bins < 1 or a bad range. Values are exact only
/// when graph.radial_graph; the caller decides whether to refuse otherwise.
ExactProfile exact_profile(const ParticleGeometry& g, const ExactOptions& options = {});
/// One-off form.
ExactProfile exact_profile(const Particle& p, const ExactOptions& options = {});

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

}  // namespace qsphere
