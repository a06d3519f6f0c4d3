// libFuzzer target: the particle JSON reader (`qsphere-particle/1`). Any input either parses to a
// particle that survives a write-and-read round trip bit for bit, or is refused with an
// InputError; anything else (a crash, a leak, undefined behaviour, another exception) is a bug.
#include <cstdint>
#include <cstring>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  qsphere::ParticleFile f;
  try {
    f = qsphere::parse_particle(text, "fuzz.json");
  } catch (const qsphere::InputError&) {
    return 0;
  }
  // What qsphere writes, it reads back to the same doubles (17 significant digits).
  const qsphere::ParticleFile g = qsphere::parse_particle(qsphere::particle_to_json(f), "round-trip.json");
  const auto& a = f.particle.spheres;
  const auto& b = g.particle.spheres;
  if (a.size() != b.size() || f.particle.enveloping_radius != g.particle.enveloping_radius) __builtin_trap();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].centre != b[i].centre || a[i].radius != b[i].radius) __builtin_trap();
  const qsphere::Particle n = qsphere::normalised(f.particle);
  if (!(n.enveloping_radius == 1.0)) __builtin_trap();
  return 0;
}
