// Reading and writing particle files, format "qsphere-particle/1" (JSON):
//   {"format": "qsphere-particle/1", "enveloping_radius": R, "spheres": [[x,y,z,r], ...], "meta": {...}}
// Lengths in the file's own unit (normalised R = 1 by convention). Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "geometry/model/particle.hpp"

namespace qsphere {

inline constexpr const char* kParticleFormat = "qsphere-particle/1";

/// A particle with the record of how it was made (generator, parameters, seed, version).
struct ParticleFile {
  Particle particle;
  nlohmann::json meta = nlohmann::json::object();
};

/// Parses and validates particle JSON `text`; `source` names it in errors (InputError).
ParticleFile parse_particle(const std::string& text, const std::string& source);

/// Reads and validates the particle file at `path`; throws InputError naming the file.
ParticleFile read_particle(const std::string& path);

/// Serialises to the file format; every number with 17 significant digits, so a round trip
/// through parse_particle is bit-exact.
std::string particle_to_json(const ParticleFile& f);

/// "%.17g" of v: the shortest fixed rule that round-trips every double.
std::string format_double(double v);

}  // namespace qsphere
