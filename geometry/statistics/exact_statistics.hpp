// Exact depth statistics of a multi-sphere particle, integrated over the exact outer-surface
// arrangement rather than sampled (its mass properties: mass_properties.hpp). Each patch lies on one subsphere, so every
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
#include "geometry/statistics/mass_properties.hpp"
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

}  // namespace qsphere
