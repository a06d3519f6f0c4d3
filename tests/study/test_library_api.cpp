// The library as the API: one reusable particle geometry, the generic patch integrator with an
// integrand of one's own, the optimisation driver (determinism, stop and resume), the scene →
// engine translation and its one set of option rules, the impact table's schema.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>

#include "dem/impact_table.hpp"
#include "dem/scene.hpp"
#include "geometry/base/error.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/particle_geometry.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/mesh/surface_mesh.hpp"
#include "geometry/mesh/mesh_check.hpp"
#include "optimize/shape_optimizer.hpp"
#include "test_support.hpp"

using namespace qsphere;
using test::make_particle;

namespace {
constexpr double kPi = std::numbers::pi;

// A user integrand: ∫ n_z² dA over the patches (n the carrier's outward normal), whose value on a
// whole sphere of radius r is 4πr²/3 and on a crease-bounded cap has a closed form.
struct NormalZSquared {
  static constexpr bool kSplitsArcs = false;
  struct Data {};
  std::size_t width() const { return 1; }
  Data prepare(const patch::Frame&, std::uint32_t) const { return {}; }
  // G(θ, φ) = ∫₀^θ n_z² r² sin θ' dθ' by the fixed rule on the frame's meridian pieces.
  void meridian(const Data&, const patch::Frame& F, const patch::ArcPoint& a, double* g) const {
    g[0] = meridian_value(F, a.theta, a.cphi, a.sphi);
  }
  static double meridian_value(const patch::Frame& F, double theta, double cphi, double sphi) {
    const auto& L = patch::legendre10();
    std::vector<double> cuts;
    patch::meridian_pieces(F, 0, theta, cuts);
    const Eigen::Vector3d az = cphi * F.b1 + sphi * F.b2;
    double s = 0;
    for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
      for (std::size_t i = 0; i < L.x.size(); ++i) {
        const double h = cuts[q + 1] - cuts[q], th = cuts[q] + h * 0.5 * (L.x[i] + 1);
        const Eigen::Vector3d n = std::cos(th) * F.pole + std::sin(th) * az;
        s += 0.5 * h * L.w[i] * std::sin(th) * F.r * F.r * n.z() * n.z();
      }
    return s;
  }
  void cuts(const Data&, const patch::Frame&, const PatchArc&, std::vector<double>&) const {}
  void finish(const Data&, const patch::Frame& F, const Patch& patch, double* sum, double*) const {
    if (!patch.antipole) return;
    constexpr int m = 48;
    for (int i = 0; i < m; ++i)
      sum[0] += meridian_value(F, kPi, std::cos(2 * kPi * i / m), std::sin(2 * kPi * i / m)) * 2 * kPi / m;
  }
};

optimize::ShapeOptimizeOptions small_run(std::uint64_t evals) {
  optimize::ShapeOptimizeOptions o;
  o.shape.n = 40;
  o.shape.rays = 20000;
  o.seed = 7;
  o.max_evals = evals;
  o.max_seconds = 0;
  return o;
}

}  // namespace

TEST(ParticleGeometry, BuildsEachPieceOnceAndSharesIt) {
  const ParticleGeometry g(generate_regular_particle({}).particle, EmbreeDevice(), "ref.json");
  EXPECT_EQ(&g.normalised(), &g.particle()) << "R = 1: the particle is its own normalised form";
  EXPECT_EQ(&g.normalised_caster(), &g.caster());
  // From many threads at once: one surface, one report.
  std::vector<const OuterSurface*> seen(64);
  tbb::parallel_for(0, 64, [&](int i) { seen[i] = &g.surface(); });
  EXPECT_EQ(std::set<const OuterSurface*>(seen.begin(), seen.end()).size(), 1u);
  std::vector<const RadialGraphReport*> reports(64);
  tbb::parallel_for(0, 64, [&](int i) { reports[i] = &g.radial_graph(); });
  EXPECT_EQ(std::set<const RadialGraphReport*>(reports.begin(), reports.end()).size(), 1u);
  EXPECT_TRUE(g.radial_graph().radial_graph);
  EXPECT_EQ(g.radial_graph().exposed_silhouette_arcs, 0u);
  EXPECT_EQ(g.radial_graph().surface_through_o, -1);
  // The shared pieces give the same bits as the one-off forms.
  const ExactProfile a = exact_profile(g), b = exact_profile(g.particle());
  EXPECT_EQ(a.solid_angle.z_mean, b.solid_angle.z_mean);
  EXPECT_EQ(a.surface.z_median, b.surface.z_median);
  EXPECT_EQ(a.solid_angle.p, b.solid_angle.p);
  EXPECT_EQ(mass_properties(g).inertia, mass_properties(g.particle()).inertia);
}

TEST(ParticleGeometry, ScaledParticlesAreNormalisedOnceAndReportedInTheirUnit) {
  const Particle unit = generate_regular_particle({}).particle;
  Particle big = unit;
  const double R = 2.5;
  big.enveloping_radius = R;
  for (auto& s : big.spheres) {
    s.centre *= R;
    s.radius *= R;
  }
  const ParticleGeometry g(big, "big.json");
  EXPECT_NE(&g.normalised(), &g.particle());
  EXPECT_EQ(g.normalised().enveloping_radius, 1.0);
  EXPECT_EQ(g.caster().particle().enveloping_radius, R) << "rho is cast in the particle's unit";
  EXPECT_EQ(g.normalised_caster().particle().enveloping_radius, 1.0);
  // Scaling by 2.5 and back changes at most the last bit: the exact statistics agree to rounding.
  const ExactProfile e = exact_profile(g), u = exact_profile(unit);
  EXPECT_NEAR(e.solid_angle.z_mean, u.solid_angle.z_mean, 1e-15);
  EXPECT_NEAR(mass_properties(g).volume, std::pow(R, 3) * mass_properties(unit).volume, 1e-13 * std::pow(R, 3));
  // The mesh is in the particle's unit too: its vertices lie on the scaled surface.
  const MeshReport r = check_mesh(mesh_outer_surface(g, {1e-2}), g);
  EXPECT_LT(r.max_vertex_error, 1e-14 * R);
  EXPECT_TRUE(r.closed && r.manifold && r.outward);
}

TEST(ParticleGeometry, ShapesThatNeedARadialGraphAreRefusedNamingTheSource) {
  const ParticleGeometry g(make_particle({{0.5, 0, 0, 0.3}, {-0.5, 0, 0, 0.3}}), "holes.json");
  EXPECT_FALSE(g.radial_graph().radial_graph);
  try {
    g.require_radial_graph("exact values need a closed radial graph");
    FAIL();
  } catch (const GeometryError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("holes.json: outer surface: ", 0), 0u) << m;
    EXPECT_NE(m.find("exposed subsphere silhouette"), std::string::npos) << m;
    EXPECT_NE(m.find("exact values need"), std::string::npos) << m;
  }
  EXPECT_THROW(mesh_outer_surface(g), GeometryError);
}

TEST(PatchIntegral, AUserIntegrandMatchesClosedFormsOnOneAndTwoBalls) {
  // One whole ball: ∫ n_z² dA = 4πr²/3.
  const double r = 0.7;
  const ParticleGeometry one(make_particle({{0, 0, 0.2, r}}));
  const auto s1 = patch::integrate_patches(one.surface(), NormalZSquared{}, 1e-12);
  EXPECT_NEAR(s1.sum[0], 4 * kPi * r * r / 3, 1e-13);
  // Two equal balls at ±d on z (both contain O): the outer surface is each ball less the cap
  // beyond the crease plane z = 0, n_z = ±cos θ from each centre; the cap where cos θ < −d/r
  // (seen from the upper ball) is missing: ∫ = 2·2πr²·∫_{−d/r}^{1} c² dc = 4πr²(1 + (d/r)³)/3.
  const double d = 0.25;
  const ParticleGeometry two(make_particle({{0, 0, d, r}, {0, 0, -d, r}}));
  const auto s2 = patch::integrate_patches(two.surface(), NormalZSquared{}, 1e-12);
  EXPECT_NEAR(s2.sum[0], 4 * kPi * r * r * (1 + std::pow(d / r, 3)) / 3, 1e-12);
}

TEST(PatchIntegral, AToleranceBelowRoundingEndsAtTheRoundingLevelInBoundedWork) {
  // ∫₀^π 1000 sin t dt = 2000 with an absolute tolerance of 1e-30, far below the rounding of the
  // value (~2000·ε ≈ 4e-13): the quadrature must stop at the rounding floor, not bisect to depth
  // 30 (2³⁰ intervals). The floor is 50 ε ∫|f| per interval, so the result is good to a few
  // hundred ε of the integral; the evaluations are counted, not timed.
  std::size_t evaluations = 0;
  auto f = [&](double t, double* v) {
    ++evaluations;
    v[0] = 1000 * std::sin(t);
  };
  double sum = 0, err = 0, work[4];
  qsphere::patch::adaptive_gk(f, 0.0, std::numbers::pi, 1e-30, 0, 1, &sum, &err, work);
  EXPECT_NEAR(sum, 2000.0, 1e-10);
  EXPECT_LT(evaluations, 15u * 1024);  // no more than 2¹⁰ intervals
  EXPECT_LT(err, 1e-10);
  // An integrand that never settles (noise at every scale) still ends: at kMaxGkLeaves intervals.
  std::uint64_t x = 88172645463325252ull;
  evaluations = 0;
  auto noise = [&](double, double* v) {
    ++evaluations;
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;  // xorshift64
    v[0] = double(x >> 11) * 0x1.0p-53;
  };
  sum = err = 0;
  qsphere::patch::adaptive_gk(noise, 0.0, 1.0, 1e-30, 0, 1, &sum, &err, work);
  // Every interval, kept or bisected, costs 15 evaluations: at most 2·kMaxGkLeaves of them, plus
  // the ≤ 30 pending on the path the cap was reached on.
  EXPECT_GT(evaluations, 15 * qsphere::patch::kMaxGkLeaves);  // the noise did reach the cap
  EXPECT_LE(evaluations, 15 * (2 * qsphere::patch::kMaxGkLeaves + 64));
  // The intervals left when the cap is reached keep one rule each: the value is that rough, and
  // the error estimate says so (it bounds the distance to the noise's mean, 1/2).
  EXPECT_LE(std::abs(sum - 0.5), err) << sum << " ± " << err;
}

TEST(ShapeOptimizer, EvaluationBudgetsAreDeterministicAndInterruptionResumesBitForBit) {
  const ParticleGeometry ref(generate_regular_particle({}).particle, "ref");
  const optimize::ReferenceHistogram h = optimize::reference_histogram(ref, 20);
  const EmbreeDevice device;
  const auto whole = optimize::optimize_shape(h, small_run(3000), nullptr, device);
  const auto again = optimize::optimize_shape(h, small_run(3000), nullptr, device);
  ASSERT_FALSE(whole.interrupted);
  EXPECT_EQ(whole.state.x, again.state.x);
  EXPECT_EQ(whole.heldout_error, again.heldout_error);
  EXPECT_EQ(whole.stop_reason, "evaluations");
  // The held-out error is the exact histogram's: recomputed here from the particle.
  ExactOptions eo;
  eo.bins = 20;
  eo.range = std::make_pair(h.edges.front(), h.edges.back());
  const ExactProfile e = exact_profile(whole.particle, eo);
  double g = 0;
  for (int j = 0; j < 20; ++j) g += std::abs(h.p[j] - e.solid_angle.p[j]);
  EXPECT_EQ(g, whole.heldout_error);
  // Stopped by the flag at the first progress report (1024 evaluations), then resumed.
  std::atomic<bool> stop{false};
  auto o = small_run(3000);
  o.stop = &stop;
  o.progress = [&](double) { stop = true; };
  const auto cut = optimize::optimize_shape(h, o, nullptr, device);
  ASSERT_TRUE(cut.interrupted);
  EXPECT_EQ(cut.checkpoint.state.evals, 1024u);
  const auto resumed = optimize::optimize_shape(h, small_run(3000), &cut.checkpoint, device);
  EXPECT_EQ(resumed.state.x, whole.state.x);
  EXPECT_EQ(resumed.state.goal, whole.state.goal);
  EXPECT_EQ(resumed.state.evals, 3000u);
  // A run without any stopping rule is refused by the library itself.
  auto none = small_run(0);
  EXPECT_THROW(optimize::optimize_shape(h, none, nullptr, device), InputError);
}

TEST(ImpactOptions, EveryRuleIsOneFieldAndOneRule) {
  dem::ImpactOptions o;
  o.spheres = {{Eigen::Vector3d::Zero(), 1e-3}};
  o.particle = {71e9, 0.17, 2200, false};
  o.wall = {71e9, 0.17, 0, false};
  o.mass.mass = 1e-5;
  o.mass.inertia = Eigen::Matrix3d::Identity() * 4e-12;
  EXPECT_TRUE(dem::check(o).empty());
  auto first = [](const dem::ImpactOptions& b) {
    const auto p = dem::check(b);
    return p.empty() ? std::string() : p.front().field + ": " + p.front().rule;
  };
  auto b = o;
  b.wall.nu = 0.7;
  EXPECT_EQ(first(b), "wall.nu: Poisson's ratio must be in (-1, 0.5)");
  b = o;
  b.effects.tangential = dem::Tangential::coulomb;
  b.effects.friction = 0.3;
  b.effects.rotation = dem::Rotation::none;
  EXPECT_EQ(first(b), "effects.rotation: coulomb friction needs rotation: its torque would be dropped");
  b = o;
  b.mass.inertia(0, 0) = 100;
  EXPECT_EQ(first(b), "particle.inertia: must be positive definite with principal moments obeying the triangle inequality");
  b = o;
  b.v0 = -1;
  EXPECT_EQ(first(b), "impacts.v0: impact speed must be > 0 m/s");
  // The engine raises the first problem as an InputError of the options, field as entry.
  try {
    dem::ImpactEngine e{b};
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "ImpactOptions");
    EXPECT_EQ(e.entry(), "impacts.v0");
  }
}

TEST(ImpactOptions, RulesOnlyTheEngineCanCheckStillNameTheScenesLine) {
  // An automatic step longer than the explicit limit is known only once the engine resolves it.
  const std::string text = "[particle]\nscale = 2.5e-3\n" + test::kGlassMaterials +
                           "[impacts]\nv0 = 1\n[integrator]\ndt = \"auto\"\nmax_time = 1e-9\n";  // max_time: line 14
  const dem::Scene s = dem::parse_scene(text, "auto.toml");
  const std::vector<dem::Subsphere> one = {{Eigen::Vector3d::Zero(), 1.0}};
  const dem::ImpactOptions o = dem::impact_options(s, one);
  try {
    dem::make_engine(s, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "auto.toml: integrator.max_time (line 14): must be longer than dt (the step in use)");
  }
  // mass = "solid" without the solid's properties is refused by the translation, naming the key.
  dem::Scene solid = s;
  solid.mass_model = dem::MassModel::solid;
  EXPECT_THROW(dem::impact_options(solid, one), InputError);
  const dem::UnitSolid u{4.0 / 3.0 * kPi, Eigen::Vector3d(0.1, 0, 0), Eigen::Matrix3d::Identity() * 0.4 * 4.0 / 3.0 * kPi};
  const dem::ImpactOptions os = dem::impact_options(solid, one, &u);
  EXPECT_NEAR(os.mass.mass, 2200 * 4.0 / 3.0 * kPi * std::pow(2.5e-3, 3), 1e-18);
  EXPECT_NEAR(os.spheres[0].centre.x(), -0.1 * 2.5e-3, 1e-18) << "the body frame sits at the solid's centroid";
}

TEST(ImpactTable, TheSchemaNamesEveryColumnOfTheCsvInOrder) {
  const Eigen::Quaterniond q(1, 0, 0, 0);
  dem::ImpactResult r;
  r.f_max = 1.5;
  r.contacts_max = 2;
  r.steps = 7;
  const std::string csv = dem::impacts_csv(std::span(&q, 1), std::span(&r, 1));
  const std::string header = csv.substr(0, csv.find('\n'));
  std::string expected;
  for (auto c : dem::kImpactColumns) {
    if (!expected.empty()) expected += ',';
    expected.append(c);
  }
  EXPECT_EQ(header, expected);
  EXPECT_EQ(dem::impact_value(dem::impact_column("f_max"), 0, q, r), 1.5);
  EXPECT_EQ(dem::impact_value(dem::impact_column("contacts_max"), 0, q, r), 2);
  EXPECT_EQ(dem::impact_value(dem::impact_column("steps"), 0, q, r), 7);
  EXPECT_EQ(dem::impact_column("no such column"), dem::kImpactColumns.size());
}
