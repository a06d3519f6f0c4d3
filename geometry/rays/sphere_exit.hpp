// The ray–subsphere kernel shared by the Embree caster and the brute-force reference, so both
// round identically. Same length unit as the particle; u is a unit vector. Thread-safe (pure).
#pragma once

#include <cmath>

namespace qsphere {

/// A subsphere packed for the hot loop: centre (x, y, z) and radius r.
struct PackedSphere {
  double x, y, z, r;
};

/// Far intersection ρ_k = b + √(r² − |X − b·u|²), b = u·X, of the ray from O along unit u with
/// the sphere, or a negative value when the ray does not meet it (the line misses, or the sphere
/// lies wholly behind O). The perpendicular form avoids the cancellation of b² − |X|² + r², so a
/// sphere of radius 1e-9 R keeps full relative accuracy in its chord.
inline double sphere_exit(double ux, double uy, double uz, const PackedSphere& s) {
  const double b = ux * s.x + uy * s.y + uz * s.z;
  const double wx = s.x - b * ux, wy = s.y - b * uy, wz = s.z - b * uz;
  const double disc = s.r * s.r - (wx * wx + wy * wy + wz * wz);
  if (disc < 0.0) return -1.0;
  const double rho = b + std::sqrt(disc);
  return rho >= 0.0 ? rho : -1.0;
}

}  // namespace qsphere
