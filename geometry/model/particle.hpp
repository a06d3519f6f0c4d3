// A multi-sphere particle: enveloping radius R and N subspheres in the particle (body) frame,
// origin O at the enveloping sphere's centre. Lengths in units of R by convention (R = 1), but
// any R is accepted. Thread-safety: plain values.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace qsphere {

/// One subsphere: centre in the particle frame, radius; same length unit as the particle.
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// A particle: the enveloping sphere (centre O, radius enveloping_radius) and its subspheres.
struct Particle {
  double enveloping_radius = 1.0;
  std::vector<Sphere> spheres;
};

/// How far a subsphere may reach outside the enveloping sphere, relative to R.
inline constexpr double kEnvelopeTolerance = 1e-12;
/// Accepted enveloping radii: the double kernels square lengths, so R must keep R² and (1e-15 R)²
/// well inside the double range.
inline constexpr double kMinEnvelopingRadius = 1e-30, kMaxEnvelopingRadius = 1e15;
/// Smallest subsphere radius relative to R that double precision resolves at the envelope.
inline constexpr double kMinRelativeRadius = 1e-15;

/// Checks the rules every particle obeys: R in [1e-30, 1e15], at least one subsphere, finite
/// centres and radii, radius > 0 and ≥ 1e-15 R, |X_k| + R_k ≤ R (1 + 1e-12). Throws InputError naming
/// `source` and the entry ("spheres[k]") on the first violation.
void validate_particle(const Particle& p, const std::string& source);

/// max_k |X_k| + R_k: the outermost reach of the subspheres (= R − z_min exactly).
double outer_reach(const Particle& p);

/// The same particle in units of its enveloping radius (R = 1).
Particle normalised(const Particle& p);

}  // namespace qsphere
