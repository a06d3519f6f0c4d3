// Wiring a scene to the DEM engine: reads the particle (geometry), scales it to metres, sets its
// mass model (enveloping sphere, exact solid, or given), builds the engine and formats the impact
// outputs (as strings; the commands write them atomically). SI units. Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dem/ensemble.hpp"
#include "dem/impact.hpp"
#include "dem/scene.hpp"

namespace qsphere::cli {

/// The engine options of a scene with the particle at `particle_path` (the scene's file if
/// empty): body frame at the centre of mass of the chosen mass model, lengths × scale.
/// InputError for a missing particle, or for `solid` mass of a particle whose outer surface is
/// not a closed radial graph.
dem::ImpactOptions impact_options(const dem::Scene& scene, const std::string& particle_path);

/// The engine for `options`, whose rule violations (std::invalid_argument) become an InputError
/// naming `scene_path`: the combinations the scene parser cannot see alone.
dem::ImpactEngine make_engine(const std::string& scene_path, const dem::ImpactOptions& options);

/// The orientations of the ensemble: the scene's file (its first `count` if count > 0), or
/// `count` samples under `seed`.
std::vector<Eigen::Quaterniond> impact_orientations(const dem::Scene& scene, std::uint64_t count, std::uint64_t seed);

/// impacts.csv: one row per impact (columns fixed, see the README), shortest round-trip numbers.
std::string impacts_csv(std::span<const Eigen::Quaterniond> q, std::span<const dem::ImpactResult> r);

}  // namespace qsphere::cli
