// The paper's regular (reference) particle: N equal subspheres of radius R_k = radius·R, centre k
// on the ray through grid node k at a random distance with R − depth·R ≤ |X_k| + R_k ≤ R.
// Normalised units (R = 1). Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <string>

#include "geometry/model/particle_io.hpp"

namespace qsphere {

enum class GridKind { Fibonacci, Icosphere };

struct RegularParticleOptions {
  std::size_t n = 300;       ///< number of subspheres (for Icosphere: 10·4^L + 2)
  double radius = 0.2;       ///< R_k / R
  double depth = 0.05;       ///< width of the band for |X_k| + R_k, / R
  GridKind grid = GridKind::Fibonacci;
  std::uint64_t seed = 1;
};

/// Builds the particle; |X_k| = R − R_k − depth·R·U_k with U_k uniform in [0, 1) drawn from the
/// counter RNG (seed, stream 0, index k). meta records generator, parameters, grid, seed, RNG and
/// version. Throws InputError for n < 1, radius ∉ (0, 1], depth ∉ [0, 1 − radius], or an
/// icosphere n that is not 10·4^L + 2.
ParticleFile generate_regular_particle(const RegularParticleOptions& options);

inline std::string to_string(GridKind g) { return g == GridKind::Fibonacci ? "fibonacci" : "icosphere"; }

}  // namespace qsphere
