// One particle's reusable geometry: the particle as given and normalised (R = 1), exact ray
// casters on a shared Embree device, the outer-surface arrangement and its radial-graph report,
// each built once on first use and shared by profile, exact statistics, mass properties, meshes,
// renders and the optimiser's final checks. Lengths: the particle's unit, or R where a name says
// "normalised". Thread-safety: const methods may be called from many threads and TBB tasks (lazy
// members are built once under tbb::collaborative_call_once, whose waiters help the build).
#pragma once

#include <memory>
#include <string>

#include "geometry/rays/embree_device.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/rays/radial_depth.hpp"

namespace qsphere {

class ParticleGeometry {
 public:
  /// `p` should satisfy validate_particle; `source` names it in errors (its file, usually).
  ParticleGeometry(Particle p, const EmbreeDevice& device, std::string source = "particle");
  /// One-off form with a device of its own.
  explicit ParticleGeometry(Particle p, std::string source = "particle");
  ~ParticleGeometry();
  ParticleGeometry(ParticleGeometry&&) noexcept;
  ParticleGeometry& operator=(ParticleGeometry&&) noexcept;

  const Particle& particle() const;    ///< as given (its own length unit)
  const Particle& normalised() const;  ///< the same in units of R (the same object when R = 1)
  double enveloping_radius() const;    ///< R, in the particle's unit
  const std::string& source() const;
  const EmbreeDevice& device() const;

  /// Exact ρ in the particle's unit (rho, sampled profiles, mesh checks).
  const RayCaster& caster() const;
  /// Exact ρ in units of R (deepest point, radial-graph probes); caster() itself when R = 1.
  const RayCaster& normalised_caster() const;
  /// The outer surface of the normalised particle (exact statistics, mass properties, meshes).
  const OuterSurface& surface() const;
  /// Whether that surface is a closed radial graph from O, found exactly and cross-checked by probes.
  const RadialGraphReport& radial_graph() const;
  /// Throws GeometryError naming source() unless radial_graph() holds; `need` says what needs it,
  /// e.g. "exact values need a closed radial graph".
  void require_radial_graph(const std::string& need) const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace qsphere
