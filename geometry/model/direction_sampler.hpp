// Direction sets on the unit sphere, generated on the fly by index (no storage for 1e7 rays):
// deterministic spherical Fibonacci or seeded random, under the solid-angle or paper-angles
// measure. Unit vectors in the particle frame. Thread-safety: immutable value type.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "geometry/base/counter_rng.hpp"
#include "geometry/model/sphere_grid.hpp"

namespace qsphere {

/// How directions are weighted. SolidAngle: uniform on the sphere (dΩ = sinφ dφ dψ, the paper's
/// Eq. (2) with A = 4πR²). PaperAngles: φ ∈ [0, π] and ψ ∈ [0, 2π] uniform ("white noise" angles
/// of the paper), which over-weights the poles by 1/sin φ relative to solid angle.
enum class Measure { SolidAngle, PaperAngles };

/// Direction i of a set of `count`: Fibonacci (or its (φ, ψ) analogue, a rank-1 lattice in the
/// angle rectangle) when `random` is false, else counter-based random numbers from `seed`.
struct DirectionSampler {
  std::uint64_t count = 0;
  Measure measure = Measure::SolidAngle;
  bool random = false;
  std::uint64_t seed = 0;

  Eigen::Vector3d operator()(std::uint64_t i) const {
    if (measure == Measure::SolidAngle) {
      if (!random) return fibonacci_node(i, count);
      const double z = 1.0 - 2.0 * counter_uniform(seed, 1, i);
      const double az = 2.0 * std::numbers::pi * counter_uniform(seed, 2, i);
      const double s = std::sqrt(std::max(0.0, (1.0 - z) * (1.0 + z)));
      return {s * std::cos(az), s * std::sin(az), z};
    }
    double a, b;  // φ/π and ψ/2π in [0, 1)
    if (!random) {
      constexpr double inv_phi = 0.6180339887498948482;
      a = (static_cast<double>(i) + 0.5) / static_cast<double>(count);
      const double t = static_cast<double>(i) * inv_phi;
      b = t - std::floor(t);
    } else {
      a = counter_uniform(seed, 1, i);
      b = counter_uniform(seed, 2, i);
    }
    return angles_to_direction(std::numbers::pi * a, 2.0 * std::numbers::pi * b);
  }

  /// u = (sin φ cos ψ, sin φ sin ψ, cos φ): polar angle φ from +z, azimuth ψ, radians.
  static Eigen::Vector3d angles_to_direction(double phi, double psi) {
    return {std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi)};
  }
};

inline std::string to_string(Measure m) {
  return m == Measure::SolidAngle ? "uniform" : "paper-angles";
}

}  // namespace qsphere
