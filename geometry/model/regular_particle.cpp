// Regular reference particle generator. Normalised units. Thread-safety: pure function.
#include "geometry/model/regular_particle.hpp"

#include <stdexcept>

#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/sphere_grid.hpp"
#include "geometry/base/version.hpp"

namespace qsphere {

ParticleFile generate_regular_particle(const RegularParticleOptions& o) {
  require(o.n >= 1, "RegularParticleOptions", "n", "must be >= 1");
  require(o.radius > 0.0 && o.radius <= 1.0, "RegularParticleOptions", "radius", "must be in (0, 1]");
  require(o.depth >= 0.0 && o.depth <= 1.0 - o.radius, "RegularParticleOptions", "depth",
          "must be in [0, 1 - radius] so that |X_k| >= 0");
  std::vector<Eigen::Vector3d> nodes;
  if (o.grid == GridKind::Fibonacci) {
    nodes = fibonacci_nodes(o.n);
  } else {
    const int level = icosphere_level_for(o.n);
    require(level >= 0, "RegularParticleOptions", "n", "icosphere grids have 10*4^L + 2 nodes (12, 42, 162, 642, ...)");
    nodes = icosphere(level).nodes;
  }
  ParticleFile f;
  f.particle.enveloping_radius = 1.0;
  for (std::size_t k = 0; k < o.n; ++k) {
    const double reach = 1.0 - o.depth * counter_uniform(o.seed, 0, k);  // |X_k| + R_k
    f.particle.spheres.push_back({(reach - o.radius) * nodes[k], o.radius});
  }
  f.meta = {{"generator", "regular"},
            {"parameters",
             {{"n", o.n}, {"radius", o.radius}, {"depth", o.depth}, {"grid", to_string(o.grid)}}},
            {"seed", o.seed},
            {"rng", kCounterRngName},
            {"version", kVersion}};
  return f;
}

}  // namespace qsphere
