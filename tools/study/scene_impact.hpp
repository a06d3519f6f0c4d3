// The particle side of a scene: reads the particle file and, for mass = "solid", its exact mass
// properties (geometry; for mass = "shape" those the file carries), then lets dem/ translate the scene into engine options: the one
// translation the CLI and the Python module share. SI units. Thread-safety: pure functions.
#pragma once

#include <string>

#include "dem/impact.hpp"
#include "dem/scene.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/model/particle_io.hpp"

namespace qsphere::optimize {

/// The engine options of `scene` for the particle at `particle_path` (the scene's particle.file
/// if empty), normalised by R and scaled by the scene. InputError for a missing particle;
/// GeometryError naming the file for mass = "solid" of a particle whose outer surface is not a
/// closed radial graph.
dem::ImpactOptions scene_impact_options(const dem::Scene& scene, const std::string& particle_path);

/// The same for a particle already read (normalised, R = 1); `source` names it in errors. Not for
/// mass = "shape" (the particle's file carries those: the ParticleFile form).
dem::ImpactOptions scene_impact_options(const dem::Scene& scene, const Particle& normalised_particle, const std::string& source);

/// The same for a particle file as read (any R): for mass = "shape" the fitted shape's mass
/// properties it carries (meta.shape_mass), normalised by its R; InputError naming `source` when
/// it carries none.
dem::ImpactOptions scene_impact_options(const dem::Scene& scene, const ParticleFile& file, const std::string& source);

}  // namespace qsphere::optimize
