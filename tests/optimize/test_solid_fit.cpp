// Balls fitted to mesh solids: one ball to a sphere's mesh does at least as well as the sphere
// itself, growing to a target stops at the first count that reaches it with the whole curve, the
// same options give the same balls, and options that cannot run are refused. The mesh's unit.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/base/error.hpp"
#include "geometry/shape/union_solid_overlap.hpp"
#include "geometry/shape/voxel_image.hpp"
#include "optimize/solid_fit.hpp"
#include "test_meshes.hpp"

using namespace qsphere;

namespace {

SolidMesh icosphere(int level, double ax = 1, double ay = 1, double az = 1) {
  return make_solid_mesh(test::icosphere_soup(level, ax, ay, az), "icosphere");
}

}  // namespace

TEST(SolidFit, OneBallFitsASpheresMeshAtLeastAsWellAsTheSphere) {
  // The mesh (320 triangles) lies inside the unit sphere: the unit ball's error is the faceting's,
  // |B \ M| / |M|; the fitted ball must do at least as well (it can shrink to split the error).
  const SolidMesh m = icosphere(2);
  const double sphere_error = union_solid_overlap(std::vector<Sphere>{{{0, 0, 0}, 1.0}}, m).symmetric_difference /
                              solid_mass_properties(m).volume;
  optimize::SolidFitOptions o;
  o.n = 1;
  o.evals_per_n = 300;
  o.candidates = 500;
  const optimize::SolidFitResult r = optimize::fit_solid(m, o);
  ASSERT_EQ(r.spheres.size(), 1u);
  const double err = r.overlap.symmetric_difference / r.overlap.solid_volume;
  EXPECT_LE(err, sphere_error) << "fitted " << err << ", the circumscribed ball " << sphere_error;
  EXPECT_LT(r.spheres[0].centre.norm(), 0.02);
  EXPECT_NEAR(r.spheres[0].radius, 0.98, 0.03);
  EXPECT_EQ(r.stop_reason, "n");
  EXPECT_NEAR(r.curve.back().symmetric_difference, err, 1e-8) << "the curve's last point is the result";
}

TEST(SolidFit, OneBallFitsAVoxelisedBallToTheVoxelSize) {
  // The voxels whose centres lie in a ball of radius 6.2 (h = 0.5 m, anisotropy none): the solid
  // differs from the ball only within half a voxel diagonal of its sphere, so the true ball's
  // error is below the shell's relative volume 3 √3 h / r (a bound); the fitted ball must do at
  // least as well as the true ball and lie within a voxel of it.
  const double h = 0.5, r = 6.2;
  const Eigen::Vector3d c(8.1, 7.7, 8.3);
  VoxelImage im;
  im.size = {33, 32, 34};
  im.spacing = Eigen::Vector3d::Constant(h);
  im.solid.resize(33 * 32 * 34);
  for (std::size_t k = 0; k < 34; ++k)
    for (std::size_t j = 0; j < 32; ++j)
      for (std::size_t i = 0; i < 33; ++i) im.solid[i + 33 * (j + 32 * k)] = (h * Eigen::Vector3d(i, j, k) - c).norm() <= r;
  const SolidMesh m = voxel_solid_mesh(im, "voxel ball");
  const double V = solid_mass_properties(m).volume;
  const double true_error = union_solid_overlap(std::vector<Sphere>{{c, r}}, m).symmetric_difference / V;
  EXPECT_LT(true_error, 3 * std::sqrt(3.0) * h / r);
  optimize::SolidFitOptions o;
  o.n = 1;
  o.evals_per_n = 300;
  o.candidates = 500;
  const optimize::SolidFitResult fit = optimize::fit_solid(m, o);
  ASSERT_EQ(fit.spheres.size(), 1u);
  EXPECT_LE(fit.overlap.symmetric_difference / V, true_error * (1 + 1e-9));
  EXPECT_LT((fit.spheres[0].centre - c).norm(), h);
  EXPECT_NEAR(fit.spheres[0].radius, r, h);
  EXPECT_TRUE(std::isfinite(fit.overlap.error));
}

TEST(SolidFit, GrowingStopsAtTheFirstCountThatReachesTheTarget) {
  const SolidMesh m = icosphere(2, 2, 1, 1);  // an ellipsoid 2 : 1 : 1
  optimize::SolidFitOptions o;
  o.target = 0.08;
  o.evals_per_n = 200;
  o.candidates = 800;
  const optimize::SolidFitResult r = optimize::fit_solid(m, o);
  ASSERT_FALSE(r.curve.empty());
  EXPECT_EQ(r.stop_reason, "target");
  EXPECT_LE(r.curve.back().symmetric_difference, o.target);
  for (std::size_t i = 0; i < r.curve.size(); ++i) EXPECT_EQ(r.curve[i].n, i + 1) << "counts from 1, one at a time";
  // Each count is a fit of its own (from its greedy start): the curve's last point is the result,
  // and a fixed-count fit of that many balls with the same options gives the same error.
  EXPECT_NEAR(r.overlap.symmetric_difference / r.overlap.solid_volume, r.curve.back().symmetric_difference, 1e-9);
  optimize::SolidFitOptions fixed = o;
  fixed.n = r.curve.back().n;
  fixed.target = 0;
  EXPECT_EQ(optimize::fit_solid(m, fixed).curve.back().symmetric_difference, r.curve.back().symmetric_difference);
  EXPECT_EQ(r.spheres.size(), r.curve.back().n);
  EXPECT_GT(r.curve.size(), 1u) << "one ball cannot fit a 2 : 1 : 1 ellipsoid to 8 %";
}

TEST(SolidFit, TheSameOptionsGiveTheSameBalls) {
  const SolidMesh m = icosphere(2, 2, 1, 1);
  optimize::SolidFitOptions o;
  o.n = 3;
  o.evals_per_n = 150;
  o.candidates = 400;
  const auto a = optimize::fit_solid(m, o), b = optimize::fit_solid(m, o);
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  for (std::size_t k = 0; k < a.spheres.size(); ++k) {
    EXPECT_EQ(a.spheres[k].centre, b.spheres[k].centre);
    EXPECT_EQ(a.spheres[k].radius, b.spheres[k].radius);
  }
  // The seed drives the random search that follows the (deterministic) gradient descent.
  o.seed = 2;
  const auto c = optimize::fit_solid(m, o);
  bool differs = false;
  for (std::size_t k = 0; k < a.spheres.size(); ++k)
    differs = differs || c.spheres[k].centre != a.spheres[k].centre || c.spheres[k].radius != a.spheres[k].radius;
  EXPECT_TRUE(differs) << "the seed is used";
}

TEST(SolidFit, OptionsThatCannotRunAreRefused) {
  const SolidMesh m = icosphere(1);
  optimize::SolidFitOptions o;
  EXPECT_THROW(optimize::fit_solid(m, o), InputError) << "neither a count nor a target";
  o.n = 2;
  o.evals_per_n = 0;
  EXPECT_THROW(optimize::fit_solid(m, o), InputError) << "no budget";
  o.evals_per_n = 10;
  o.target = 3;
  EXPECT_THROW(optimize::fit_solid(m, o), InputError) << "a target beyond 2";
}
