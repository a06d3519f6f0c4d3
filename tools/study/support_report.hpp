// The record of `qsphere support`: where a wall meets the particle (support-function owner
// regions, support depth, contact radius) and the single-contact impacts a scene predicts, exact
// or sampled, as the statistics and as JSON (qsphere-support/1). Geometry /R, forces N, times s.
// Thread-safety: pure functions (the statistics run on TBB).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "dem/scene.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/statistics/support.hpp"
#include "optimize/contact_statistics.hpp"

namespace qsphere::optimize {

struct SupportReportOptions {
  std::string measure;  ///< "" (the scene's orientation sampling), "uniform" or "paper-angles"
  std::uint64_t normals = 0;  ///< > 0: sample this many directions instead of the exact integrals
  bool random = false;        ///< normals: Monte Carlo directions from `seed` instead of the lattice
  std::uint64_t seed = 0;
  int bins = 40;
  double tol = 1e-10;  ///< error budget of the exact integrals
  std::uint64_t multi_contact_directions = 200000;
};

struct SupportReport {
  bool sampled = false, paper = false;
  SupportRegions regions;  ///< exact mode only
  ContactStatistics contact;
  /// qsphere-support/1 without "wall_time_s" (machine-dependent): the caller adds it.
  nlohmann::json json;
};

/// The support statistics of the normalised particle `p` (read from `particle_source`) under
/// `scene` (its materials, v0, mass and rotation models). InputError for options out of range
/// (naming the option) and the scene's errors. `file`, the particle's file as read (any R), gives
/// the scene's mass = "shape" the fitted shape's mass properties it carries.
SupportReport support_report(const Particle& p, const std::string& particle_source, const dem::Scene& scene,
                             const SupportReportOptions& o, const ParticleFile* file = nullptr);

}  // namespace qsphere::optimize
