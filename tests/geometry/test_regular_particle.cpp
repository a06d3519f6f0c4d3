// The paper's regular reference particle: the generation rule, determinism, rejected parameters.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/model/sphere_grid.hpp"

using namespace qsphere;

TEST(RegularParticle, FollowsThePapersRule) {
  RegularParticleOptions o;  // N = 300, R_k = 0.2 R, depth 0.05 R
  const ParticleFile f = generate_regular_particle(o);
  ASSERT_EQ(f.particle.spheres.size(), 300u);
  EXPECT_NO_THROW(validate_particle(f.particle, "generated"));
  const auto nodes = fibonacci_nodes(300);
  double lo = 1, hi = 0;
  for (std::size_t k = 0; k < 300; ++k) {
    const Sphere& s = f.particle.spheres[k];
    EXPECT_EQ(s.radius, 0.2);
    EXPECT_NEAR(s.centre.cross(nodes[k]).norm(), 0.0, 1e-16) << "centre on the ray through node k";
    EXPECT_GT(s.centre.dot(nodes[k]), 0.0);
    const double reach = s.centre.norm() + s.radius;
    EXPECT_GE(reach, 0.95 - 1e-15);
    EXPECT_LE(reach, 1.0 + 1e-15);
    lo = std::min(lo, reach);
    hi = std::max(hi, reach);
  }
  // 300 uniform draws fill the band: the gap at each end is ~depth/300.
  EXPECT_LT(lo, 0.951);
  EXPECT_GT(hi, 0.999);
  EXPECT_EQ(f.meta["seed"], 1);
  EXPECT_EQ(f.meta["generator"], "regular");
}

TEST(RegularParticle, SameSeedSameBytes) {
  RegularParticleOptions o;
  o.seed = 42;
  const std::string a = particle_to_json(generate_regular_particle(o));
  EXPECT_EQ(a, particle_to_json(generate_regular_particle(o)));
  o.seed = 43;
  EXPECT_NE(a, particle_to_json(generate_regular_particle(o)));
}

TEST(RegularParticle, IcosphereGridAndBadParameters) {
  RegularParticleOptions o;
  o.grid = GridKind::Icosphere;
  o.n = 162;
  EXPECT_EQ(generate_regular_particle(o).particle.spheres.size(), 162u);
  o.n = 300;
  EXPECT_THROW(generate_regular_particle(o), qsphere::InputError);
  o = {};
  o.radius = 0;
  EXPECT_THROW(generate_regular_particle(o), qsphere::InputError);
  o = {};
  o.depth = 0.9;
  EXPECT_THROW(generate_regular_particle(o), qsphere::InputError);
}

TEST(RegularParticle, SingleSubsphere) {
  RegularParticleOptions o;
  o.n = 1;
  o.radius = 1.0;
  o.depth = 0.0;
  const Particle p = generate_regular_particle(o).particle;
  ASSERT_EQ(p.spheres.size(), 1u);
  EXPECT_EQ(p.spheres[0].centre.norm(), 0.0);
}
