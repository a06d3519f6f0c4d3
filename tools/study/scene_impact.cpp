// Scene-to-engine wiring: the particle file and its solid (geometry) handed to dem/. SI units.
// Thread-safety: pure functions.
#include "tools/study/scene_impact.hpp"

#include "geometry/model/clump_io.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/model/particle_io.hpp"

namespace qsphere::optimize {

dem::ImpactOptions scene_impact_options(const dem::Scene& s, const std::string& particle_path) {
  const std::string path = particle_path.empty() ? s.particle_file : particle_path;
  if (path.empty()) throw InputError(s.source, "particle.file", "no particle: give particle.file or --particle");
  return scene_impact_options(s, read_any_clump(path).file, path);
}

dem::ImpactOptions scene_impact_options(const dem::Scene& s, const ParticleFile& f, const std::string& path) {
  const Particle p = normalised(f.particle);
  if (s.mass_model != dem::MassModel::shape) return scene_impact_options(s, p, path);
  const std::optional<MassProperties> m = carried_shape_mass(f.meta, path);
  if (!m)
    throw InputError(path, "meta.shape_mass", "mass = \"shape\" (" + s.where("particle.mass") + " of " + s.source +
                                                  ") needs the fitted shape's mass properties, which qsphere fit writes; this particle carries none");
  const double R = f.particle.enveloping_radius, R3 = R * R * R;
  const dem::UnitSolid solid{m->volume / R3, m->centroid / R, m->inertia / (R3 * R * R)};
  std::vector<dem::Subsphere> spheres;
  for (const auto& sp : p.spheres) spheres.push_back({sp.centre, sp.radius});
  return dem::impact_options(s, spheres, &solid);
}

dem::ImpactOptions scene_impact_options(const dem::Scene& s, const Particle& p, const std::string& path) {
  std::vector<dem::Subsphere> spheres;
  for (const auto& sp : p.spheres) spheres.push_back({sp.centre, sp.radius});
  if (s.mass_model == dem::MassModel::shape)
    throw InputError(s.source, s.where("particle.mass"), "mass = \"shape\" needs a particle file that carries the fitted shape's mass properties");
  if (s.mass_model != dem::MassModel::solid) return dem::impact_options(s, spheres);
  // The solid of any clump: the radial solid, or the union with its cavities filled.
  const MassProperties m = clump_properties(ParticleGeometry(p, EmbreeDevice(), path)).solid;
  const dem::UnitSolid solid{m.volume, m.centroid, m.inertia};
  return dem::impact_options(s, spheres, &solid);
}

}  // namespace qsphere::optimize
