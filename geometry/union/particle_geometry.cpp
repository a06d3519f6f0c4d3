// Lazily built, shared per-particle geometry. Units as the header. Thread-safety: each lazy member
// is built once under its own tbb::collaborative_once_flag (the builders run TBB work: a thread
// waiting for a build helps with it instead of blocking a worker, and a TBB task that asks for a
// member while it is being built cannot deadlock); after that everything is read-only.
#include "geometry/union/particle_geometry.hpp"

#include <tbb/collaborative_call_once.h>

#include <optional>

#include "geometry/base/error.hpp"

namespace qsphere {

struct ParticleGeometry::State {
  Particle particle;
  std::optional<Particle> normalised;  // empty when R = 1: particle is its own normalised form
  std::string source;
  EmbreeDevice device;
  tbb::collaborative_once_flag caster_once, normalised_caster_once, surface_once, graph_once;
  std::optional<RayCaster> caster, normalised_caster;
  std::optional<OuterSurface> surface;
  std::optional<RadialGraphReport> graph;

  State(Particle p, const EmbreeDevice& d, std::string src) : particle(std::move(p)), source(std::move(src)), device(d) {
    if (particle.enveloping_radius != 1.0) normalised = qsphere::normalised(particle);
  }
  const Particle& unit() const { return normalised ? *normalised : particle; }
};

ParticleGeometry::ParticleGeometry(Particle p, const EmbreeDevice& device, std::string source)
    : s_(std::make_unique<State>(std::move(p), device, std::move(source))) {}
ParticleGeometry::ParticleGeometry(Particle p, std::string source)
    : ParticleGeometry(std::move(p), EmbreeDevice(), std::move(source)) {}
ParticleGeometry::~ParticleGeometry() = default;
ParticleGeometry::ParticleGeometry(ParticleGeometry&&) noexcept = default;
ParticleGeometry& ParticleGeometry::operator=(ParticleGeometry&&) noexcept = default;

const Particle& ParticleGeometry::particle() const { return s_->particle; }
const Particle& ParticleGeometry::normalised() const { return s_->unit(); }
double ParticleGeometry::enveloping_radius() const { return s_->particle.enveloping_radius; }
const std::string& ParticleGeometry::source() const { return s_->source; }
const EmbreeDevice& ParticleGeometry::device() const { return s_->device; }

const RayCaster& ParticleGeometry::caster() const {
  tbb::collaborative_call_once(s_->caster_once, [&] { s_->caster.emplace(s_->particle, s_->device); });
  return *s_->caster;
}

const RayCaster& ParticleGeometry::normalised_caster() const {
  if (!s_->normalised) return caster();
  tbb::collaborative_call_once(s_->normalised_caster_once, [&] { s_->normalised_caster.emplace(*s_->normalised, s_->device); });
  return *s_->normalised_caster;
}

const OuterSurface& ParticleGeometry::surface() const {
  tbb::collaborative_call_once(s_->surface_once, [&] {
    try {
      s_->surface.emplace(outer_surface(s_->unit()));
    } catch (const GeometryError& e) {  // the builder knows no file: name this particle's
      throw GeometryError(s_->source, e.rule());
    }
  });
  return *s_->surface;
}

const RadialGraphReport& ParticleGeometry::radial_graph() const {
  tbb::collaborative_call_once(s_->graph_once, [&] { s_->graph.emplace(check_radial_graph(surface(), normalised_caster())); });
  return *s_->graph;
}

void ParticleGeometry::require_radial_graph(const std::string& need) const {
  const RadialGraphReport& g = radial_graph();
  if (!g.radial_graph) throw GeometryError(s_->source, g.summary() + ": " + need);
}

}  // namespace qsphere
