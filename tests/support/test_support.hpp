// Helpers shared by the tests: particle builders and seeded random particles. Normalised units.
// Thread-safety: pure functions.
#pragma once

#include <gsl/gsl_integration.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "geometry/base/counter_rng.hpp"
#include "geometry/model/particle.hpp"
#include "geometry/model/sphere_grid.hpp"

namespace qsphere::test {

inline Particle make_particle(std::initializer_list<std::array<double, 4>> s, double R = 1.0) {
  Particle p;
  p.enveloping_radius = R;
  for (const auto& e : s) p.spheres.push_back({Eigen::Vector3d(e[0], e[1], e[2]), e[3]});
  return p;
}

/// p with its enveloping radius set to its outer reach from O (for clumps built ball by ball).
inline Particle with_envelope(Particle p) {
  double R = 0;
  for (const auto& s : p.spheres) R = std::max(R, s.centre.norm() + s.radius);
  p.enveloping_radius = R;
  return p;
}

/// The whole contents of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A uniformly random unit vector from the counter RNG.
inline Eigen::Vector3d random_direction(std::uint64_t seed, std::uint64_t i) {
  const double z = 1.0 - 2.0 * counter_uniform(seed, 101, i);
  const double a = 2.0 * M_PI * counter_uniform(seed, 102, i);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(a), s * std::sin(a), z};
}

/// A random clump of n subspheres with radii spread over [rmin, rmax] (log-uniform), centres on
/// random rays at random distances, all inside the unit enveloping sphere.
inline Particle random_particle(std::uint64_t seed, std::size_t n, double rmin, double rmax) {
  Particle p;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = rmin * std::pow(rmax / rmin, counter_uniform(seed, 201, k));
    const double d = (1.0 - r) * std::sqrt(counter_uniform(seed, 202, k));
    p.spheres.push_back({d * random_direction(seed, k), r});
  }
  return p;
}

/// (1/2)∫₋₁¹ f(x) dx — the mean of a zonal function over the sphere with x = cos θ — by GSL's
/// adaptive Gauss–Kronrod to 1e-13 relative.
template <class F>
double half_integral(F f) {
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
  gsl_function g;
  g.function = [](double x, void* p) { return (*static_cast<F*>(p))(x); };
  g.params = &f;
  double res, err;
  gsl_integration_qags(&g, -1, 1, 0, 1e-13, 1000, w, &res, &err);
  gsl_integration_workspace_free(w);
  return res / 2;
}

/// The paper's glass for particle and wall (E 71 GPa, ν 0.17, 2200 kg/m³) as scene TOML: seven
/// lines, the [particle.material] and [wall] tables every small test scene shares.
inline const std::string kGlassMaterials = "[particle.material]\nE = 71e9\nnu = 0.17\ndensity = 2200\n[wall]\nE = 71e9\nnu = 0.17\n";

}  // namespace qsphere::test
