// Tests of the TOML impact scenes: the shipped scenes parse, and every rule breaks with a message
// that names the file, the key with its line, and the rule.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "test_support.hpp"

namespace qsphere::dem {
namespace {

const std::string kMinimal = "[particle]\nfile = \"p.json\"\nscale = 2.5e-3\n" + qsphere::test::kGlassMaterials +
                             "[impacts]\nv0 = 1\ncount = 100\n";

// kMinimal with one piece of text replaced (it must occur).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kMinimal;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "scene.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, MinimalSceneTakesDefaults) {
  const Scene s = parse_scene(kMinimal, "dir/scene.toml");
  EXPECT_EQ(s.particle_file, "dir/p.json");
  EXPECT_EQ(s.count, 100u);
  EXPECT_EQ(s.v0, 1.0);  // an integer where a number is expected is fine
  EXPECT_EQ(s.mass_model, MassModel::enveloping_sphere);
  EXPECT_EQ(s.orientation, OrientationSampling::uniform);
  EXPECT_EQ(s.effects.rotation, Rotation::isotropic);
  EXPECT_EQ(s.effects.damping, Damping::none);
  EXPECT_FALSE(s.effects.gravity);
  EXPECT_EQ(s.integrator.dt, 1e-7);
  EXPECT_TRUE(s.integrator.endpoint_correction);
}

TEST(Scene, ShippedScenesParse) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::string(QSPHERE_DATA_DIR) + "/scenes")) {
    if (f.path().extension() != ".toml") continue;
    const Scene s = load_scene(f.path().string());
    EXPECT_TRUE(std::filesystem::exists(s.particle_file)) << f.path();
    ++n;
  }
  EXPECT_GE(n, 3);
  const Scene p = load_scene(std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml");
  EXPECT_EQ(p.count, 10000u);
  EXPECT_EQ(p.orientation, OrientationSampling::paper_angles);
  EXPECT_EQ(p.integrator.dt, 1e-7);
  EXPECT_EQ(p.scale, 2.5e-3);
}

TEST(Scene, ARestitutionNearZeroBuildsItsEngineWhoseDampingHoldsTheParticleBack) {
  // The fuzzer found restitution = 1e-300 taking 23 s to calibrate (the time-domain solver crept
  // with the particle); now any positive double calibrates in bounded time. Tsuji's model then
  // has α within 3e-5 of √5: the damping holds the particle back, and at the default time limit
  // (50 undamped contact times) it is still creeping off the wall at 1.8e-8 v0 (measured; bound
  // 1e-6), the result marked incomplete.
  for (const char* e : {"1e-300", "5e-324"}) {
    const Scene s =
        parse_scene(kMinimal + "[effects]\ndamping = \"viscoelastic\"\nrestitution = " + e + "\n",
                    "scene.toml");
    const std::vector<Subsphere> one{{Eigen::Vector3d::Zero(), 1.0}};
    const ImpactEngine engine = make_engine(s, impact_options(s, one, nullptr), "p.json");
    const ImpactResult r = engine.run(Eigen::Quaterniond::Identity());
    EXPECT_LT(std::abs(r.restitution), 1e-6) << e;
    EXPECT_FALSE(r.complete) << e;
    EXPECT_TRUE(std::isfinite(r.f_max)) << e;
  }
}

TEST(Scene, EveryKeyTheParserReadsIsKnownToTheUnknownKeyCheck) {
  // The parser's table of known keys (checked before any missing key is reported) must hold
  // every key a getter reads: two scenes that together set all of them parse.
  const std::string given = R"([particle]
file = "p.json"
scale = 2.5e-3
mass = "given"
mass_kg = 1e-4
inertia = [1e-10, 1e-10, 1e-10]
centre_of_mass = [0, 0, 0]
[particle.material]
E = 71e9
nu = 0.17
rigid = false
[wall]
rigid = true
[impacts]
v0 = 1
orientation_file = "q.csv"
[effects]
normal = "hertz"
damping = "viscoelastic"
restitution = 0.8
tangential = "coulomb"
friction = 0.3
gravity = [0, 0, -9.81]
rotation = "full"
[integrator]
scheme = "velocity-verlet"
dt = "auto"
auto_fraction = 0.005
max_time = 0.01
endpoint_correction = true
[output]
histogram_bins = 20
)";
  EXPECT_EQ(error_of(given), "");
  EXPECT_EQ(error_of(kMinimal + "seed = 2\norientation = \"paper-angles\"\n"), "");
}

TEST(Scene, EveryRuleNamesKeyAndLine) {
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {kMinimal + "[effects]\ndamping = \"none\"\nfrction = 0.3\n", "effects.frction (line 16): unknown key"},
      {kMinimal + "typo = 1\n", "impacts.typo (line 14): unknown key"},
      {edited("nu = 0.17\ndensity", "nu = 0.7\ndensity"), "particle.material.nu (line 6): Poisson's ratio must be in (-1, 0.5)"},
      {edited("E = 71e9\nnu = 0.17\ndensity", "E = -1\nnu = 0.17\ndensity"), "particle.material.E (line 5): Young's modulus must be > 0 Pa"},
      {edited("[wall]\nE = 71e9\nnu = 0.17\n", ""), "missing required key \"wall\""},
      {kMinimal + "orientation_file = \"q.csv\"\n", "impacts.count (line 13): not used with orientation_file"},
      {kMinimal + "[effects]\nrestitution = 0.5\n", "effects.restitution (line 15): only with damping = \"viscoelastic\""},
      {kMinimal + "[effects]\ndamping = \"viscoelastic\"\n", "effects (line 14): missing required key \"effects.restitution\""},
      {kMinimal + "[effects]\ndamping = \"viscous\"\n", "effects.damping (line 15): unknown value \"viscous\""},
      {kMinimal + "[effects]\ntangential = \"coulomb\"\nfriction = 0.3\nrotation = \"none\"\n",
       "effects.rotation (line 17): coulomb friction needs rotation"},
      {kMinimal + "[integrator]\ndt = \"fast\"\n", "integrator.dt (line 15): must be a step in s or \"auto\""},
      {kMinimal + "[integrator]\ndt = -1e-7\n", "integrator.dt (line 15): time step must be in (0, 1) s"},
      {edited("[wall]\nE = 71e9\n", "[wall]\ndensity = 2200\nE = 71e9\n"), "wall.density (line 9): not used: the wall's mass plays no part"},
      {edited("E = 71e9\nnu = 0.17\ndensity = 2200\n[wall]\nE = 71e9\nnu = 0.17\n", "rigid = true\ndensity = 2200\n[wall]\nrigid = true\n"),
       "wall.rigid (line 8): particle and wall cannot both be rigid"},
      {kMinimal + "[integrator]\ndt = 1e-7\nmax_time = 1e-8\n", "integrator.max_time (line 16): must be longer than dt"},
      {kMinimal + "[integrator]\nendpoint_correction = \"yes\"\n", "integrator.endpoint_correction (line 15): must be true or false"},
      {kMinimal + "seed = -3\n", "impacts.seed (line 14): must be in"},
      {kMinimal + "[effects]\ngravity = [0, -9.81]\n", "effects.gravity (line 15): must be [gx, gy, gz]"},
      {"[particle\n", "scene.toml: line 1:"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find("scene.toml"), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nwanted: " << c.expect;
  }
}

}  // namespace
}  // namespace qsphere::dem
