// Particle validation. Units as particle.hpp. Thread-safety: pure functions.
#include "geometry/model/particle.hpp"

#include <cmath>
#include <sstream>

#include "geometry/base/error.hpp"

namespace qsphere {

namespace {
std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
}  // namespace

void validate_particle(const Particle& p, const std::string& source) {
  const double R = p.enveloping_radius;
  if (!std::isfinite(R) || R <= 0.0)
    throw InputError(source, "enveloping_radius", "must be finite and > 0 (got " + num(R) + ")");
  if (R < kMinEnvelopingRadius || R > kMaxEnvelopingRadius)
    throw InputError(source, "enveloping_radius",
                     "must be in [1e-30, 1e15] (got " + num(R) + "): rescale the length unit");
  if (p.spheres.empty()) throw InputError(source, "spheres", "the sphere list is empty");
  for (std::size_t k = 0; k < p.spheres.size(); ++k) {
    const Sphere& s = p.spheres[k];
    const std::string entry = "spheres[" + std::to_string(k) + "]";
    if (!s.centre.allFinite() || !std::isfinite(s.radius))
      throw InputError(source, entry, "all values must be finite numbers");
    if (s.radius <= 0.0)
      throw InputError(source, entry, "radius must be > 0 (got " + num(s.radius) + ")");
    if (s.radius < kMinRelativeRadius * R)
      throw InputError(source, entry,
                       "radius " + num(s.radius) + " is below 1e-15 R, unresolvable in double precision");
    const double excess = s.centre.norm() + s.radius - R;
    if (excess > kEnvelopeTolerance * R)
      throw InputError(source, entry,
                       "subsphere reaches outside the enveloping sphere by " + num(excess / R) +
                           " R (|X|+r must be <= R within 1e-12 R)");
  }
}

Particle normalised(const Particle& p) {
  Particle q = p;
  q.enveloping_radius = 1.0;
  for (auto& s : q.spheres) {
    s.centre /= p.enveloping_radius;
    s.radius /= p.enveloping_radius;
  }
  return q;
}

double outer_reach(const Particle& p) {
  double m = 0.0;
  for (const Sphere& s : p.spheres) m = std::max(m, s.centre.norm() + s.radius);
  return m;
}

}  // namespace qsphere
