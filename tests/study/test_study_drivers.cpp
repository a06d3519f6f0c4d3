// The application drivers called as a library: scene_impact_options (the scene's mass models and
// scaling against closed forms: the enveloping sphere, one ball's solid, a lens-cut pair) and
// support_report (owner probabilities, support depth and the predicted Hertz impact of a sphere
// and of two tangent balls against their closed forms). Geometry /R in, SI out.
// Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/hertz.hpp"
#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "test_support.hpp"
#include "tools/study/scene_impact.hpp"
#include "tools/study/support_report.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double R = 2.5e-3, rho = 2200, E = 71e9, nu = 0.17, v0 = 1.0;

dem::Scene scene(const std::string& mass, const std::string& orientation = "uniform", const std::string& rotation = "isotropic") {
  return dem::parse_scene("[particle]\nscale = 2.5e-3\nmass = \"" + mass +
                              "\"\n[particle.material]\nE = 71e9\nnu = 0.17\ndensity = 2200\n"
                              "[wall]\nE = 71e9\nnu = 0.17\n[impacts]\nv0 = 1.0\norientation = \"" + orientation +
                              "\"\n[effects]\nrotation = \"" + rotation + "\"\n",
                          "scene.toml");
}

// Relative closeness for quantities from the exact mass-property integrals (error budget ~1e-12
// of the volume): 1e-9 leaves three orders of margin and still catches any wrong power of R.
void expect_rel(double got, double want, double rel, const char* what) {
  EXPECT_NEAR(got, want, rel * std::abs(want)) << what;
}

}  // namespace

TEST(SceneImpact, TheEnvelopingSphereMassScalesTheClumpByR) {
  const Particle p = make_particle({{0.3, 0, 0, 0.6}, {-0.2, 0.1, 0.4, 0.5}});
  const dem::ImpactOptions o = optimize::scene_impact_options(scene("enveloping-sphere"), p, "two.json");
  const double m = rho * 4.0 / 3.0 * kPi * R * R * R;  // 1.44e-4 kg, the paper's value
  expect_rel(o.mass.mass, m, 1e-15, "mass");
  EXPECT_TRUE(o.mass.inertia.isApprox(Eigen::Matrix3d::Identity() * 0.4 * m * R * R, 1e-15));
  ASSERT_EQ(o.spheres.size(), 2u);
  EXPECT_TRUE(o.spheres[1].centre.isApprox(Eigen::Vector3d(-0.2, 0.1, 0.4) * R, 1e-15)) << "body frame about O";
  EXPECT_DOUBLE_EQ(o.spheres[0].radius, 0.6 * R);
  EXPECT_EQ(o.particle.E, E);
  EXPECT_EQ(o.wall.nu, nu);
  EXPECT_EQ(o.v0, v0);
}

TEST(SceneImpact, ASolidBallIsItsOwnMassAboutItsCentre) {
  // One ball of radius 0.5 at (0.2, 0, 0): m = ρ·(4/3)π(0.5R)³, I = (2/5) m (0.5R)² about its
  // centre, which becomes the body origin.
  const Particle p = make_particle({{0.2, 0, 0, 0.5}});
  const dem::ImpactOptions o = optimize::scene_impact_options(scene("solid"), p, "ball.json");
  const double r = 0.5 * R, m = rho * 4.0 / 3.0 * kPi * r * r * r;
  expect_rel(o.mass.mass, m, 1e-9, "mass");
  for (int i = 0; i < 3; ++i) expect_rel(o.mass.inertia(i, i), 0.4 * m * r * r, 1e-9, "principal moment");
  EXPECT_LT(o.mass.inertia.cwiseAbs().maxCoeff() - o.mass.inertia.diagonal().cwiseAbs().maxCoeff(), 1e-9 * 0.4 * m * r * r)
      << "no products of inertia";
  EXPECT_LT(o.spheres[0].centre.norm(), 1e-9 * R) << "the ball's centre is the centre of mass";
}

TEST(SceneImpact, ASolidLensCutPairHasTheUnionsVolume) {
  // Two balls of radius a at ±s on x: V = 2·(4/3)πa³ − π(4a + D)(2a − D)²/12 with D = 2s (the
  // lens of the overlap), centroid O by symmetry.
  const double a = 0.45, s = 0.25, D = 2 * s;
  const Particle p = make_particle({{s, 0, 0, a}, {-s, 0, 0, a}});
  const dem::ImpactOptions o = optimize::scene_impact_options(scene("solid"), p, "pair.json");
  const double V = 2 * 4.0 / 3.0 * kPi * a * a * a - kPi * (4 * a + D) * (2 * a - D) * (2 * a - D) / 12;
  expect_rel(o.mass.mass, rho * V * R * R * R, 1e-9, "mass");
  EXPECT_NEAR(o.spheres[0].centre.x(), s * R, 1e-9 * R);
  EXPECT_NEAR(o.spheres[1].centre.x(), -s * R, 1e-9 * R);
  EXPECT_GT(o.mass.inertia(1, 1), o.mass.inertia(0, 0)) << "elongated along x: the smallest moment about x";
}

TEST(SceneImpact, AMissingParticleIsAnInputErrorNamingTheKey) {
  try {
    optimize::scene_impact_options(scene("enveloping-sphere"), "");
    FAIL() << "no particle given";
  } catch (const InputError& e) {
    EXPECT_EQ(e.entry(), "particle.file");
  }
  EXPECT_THROW(optimize::scene_impact_options(scene("enveloping-sphere"), "/nonexistent/particle.json"), InputError);
}

TEST(SupportReport, ACentredSphereIsOneOwnerWithHertzsImpact) {
  const Particle p = make_particle({{0, 0, 0, 1.0}});
  const optimize::SupportReport r = optimize::support_report(p, "sphere.json", scene("enveloping-sphere"), {});
  const auto& j = r.json;
  EXPECT_EQ(j["format"], "qsphere-support/1");
  EXPECT_EQ(j["method"], "exact");
  ASSERT_EQ(j["owners"].size(), 1u);
  EXPECT_NEAR(j["owners"][0]["probability"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["support_depth"]["mean"].get<double>(), 0.0, 1e-12);
  // Hertz (Johnson §11.4) for a ball of radius R on the wall, the enveloping sphere's mass: the
  // same closed form dem/ is verified against; the statistics integrate a constant, so 1e-10.
  const double Estar = E / (2 * (1 - nu * nu)), m = rho * 4.0 / 3.0 * kPi * R * R * R;
  const dem::HertzImpact h = dem::hertz_impact(dem::hertz_stiffness(Estar, R), m, v0);
  EXPECT_NEAR(j["predicted"]["f_max_mean"].get<double>(), h.f_max, 1e-10 * h.f_max);
  EXPECT_NEAR(j["predicted"]["t_contact_mean"].get<double>(), h.t_contact, 1e-10 * h.t_contact);
  EXPECT_NEAR(j["predicted"]["f_max_std"].get<double>(), 0.0, 1e-6 * h.f_max);
  EXPECT_EQ(j["predicted"]["multi_contact_probability"].get<double>(), 0.0);
}

TEST(SupportReport, TwoTangentBallsShareTheDirectionsByHemisphere) {
  // Balls of radius ½ at ±½ z touch at O: each owns a hemisphere, h(d) = ½ + ½|cos θ|, depth
  // ½(1 − |cos θ|). Uniform: mean ¼ (E|cos θ| = ½); paper angles (θ uniform on [0, π]): mean
  // ½(1 − 2/π). Exact integrals with tol 1e-10: 1e-9.
  const Particle p = make_particle({{0, 0, 0.5, 0.5}, {0, 0, -0.5, 0.5}});
  for (const auto& [measure, mean] : {std::pair{std::string("uniform"), 0.25}, std::pair{std::string("paper-angles"), 0.5 * (1 - 2 / kPi)}}) {
    optimize::SupportReportOptions o;
    o.measure = measure;
    const auto r = optimize::support_report(p, "pair.json", scene("enveloping-sphere"), o);
    ASSERT_EQ(r.json["owners"].size(), 2u) << measure;
    for (const auto& w : r.json["owners"]) EXPECT_NEAR(w["probability"].get<double>(), 0.5, 1e-9) << measure;
    EXPECT_NEAR(r.json["support_depth"]["mean"].get<double>(), mean, 1e-9) << measure;
    EXPECT_NEAR(r.json["support_depth"]["max"].get<double>(), 0.5, 1e-9) << measure;
    EXPECT_NEAR(r.json["support_depth"]["min"].get<double>(), 0.0, 1e-9) << measure;
  }
}

TEST(SupportReport, OptionsOutOfRangeNameTheOption) {
  const Particle p = make_particle({{0, 0, 0, 1.0}});
  auto entry_of = [&](optimize::SupportReportOptions o) {
    try {
      optimize::support_report(p, "sphere.json", scene("enveloping-sphere"), o);
    } catch (const InputError& e) {
      return e.source();
    }
    return std::string();
  };
  optimize::SupportReportOptions o;
  o.bins = 0;
  EXPECT_EQ(entry_of(o), "bins");
  o = {};
  o.measure = "gaussian";
  EXPECT_EQ(entry_of(o), "measure");
  o = {};
  o.random = true;
  EXPECT_EQ(entry_of(o), "random");
  o = {};
  o.tol = 0;
  EXPECT_EQ(entry_of(o), "tol");
}
