// The single-contact prediction: the Hertz values of one sphere, the lever arm's effective mass in
// closed form, the reach factor against a brute-force Hertz trajectory, the exact contact
// statistics against sampling, and the engine's impacts of the reference against the prediction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/ensemble.hpp"
#include "dem/hertz.hpp"
#include "dem/single_contact.hpp"
#include "geometry/model/regular_particle.hpp"
#include "geometry/statistics/support.hpp"
#include "optimize/contact_statistics.hpp"
#include "test_support.hpp"

namespace qsphere::dem {
namespace {

constexpr double kPi = std::numbers::pi;
const Material kSilica{71e9, 0.17, 2200};

// The paper scene for a particle of R = 1 scaled to 2.5 mm: enveloping-sphere mass and inertia
// about O, isotropic rotation, fused silica on fused silica, v0 = 1 m/s.
ImpactOptions paper_options(const Particle& p, Rotation rotation = Rotation::isotropic) {
  const double R = 2.5e-3;
  ImpactOptions o;
  for (const auto& s : p.spheres) o.spheres.push_back({s.centre * R, s.radius * R});
  o.mass.mass = kSilica.density * 4.0 / 3.0 * kPi * R * R * R;
  o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * R * R;
  o.particle = kSilica;
  o.wall = kSilica;
  o.v0 = 1;
  o.effects.rotation = rotation;
  return o;
}

}  // namespace

TEST(SingleContact, OneCentredSphereGivesTheHertzImpact) {
  const ImpactOptions o = paper_options(test::make_particle({{0, 0, 0, 1}}));
  const ContactBody b = contact_body(o);
  const SingleContact c = single_contact(b, o.spheres[0].radius, o.spheres[0].centre, Eigen::Vector3d(0.6, 0, -0.8));
  const HertzImpact h = hertz_impact(hertz_stiffness(effective_modulus(kSilica, kSilica), 2.5e-3), o.mass.mass, 1.0);
  // No lever arm: m_eff = m, and the values are the closed form's (one expression each).
  EXPECT_EQ(c.m_eff, o.mass.mass);
  EXPECT_DOUBLE_EQ(c.f_max, h.f_max);
  EXPECT_DOUBLE_EQ(c.t_contact, h.t_contact);
  EXPECT_NEAR(c.f_max, 32.2028, 1e-4);  // the README's analytic sphere
  // Over the whole sphere of directions: one owner of 4π, no spread.
  const SupportRegions r = support_regions(test::make_particle({{0, 0, 0, 1}}));
  const auto st = optimize::contact_statistics(r, o, {});
  ASSERT_EQ(st.support.owners.size(), 1u);
  EXPECT_NEAR(st.support.owners[0].solid_angle, 4 * kPi, 1e-12);
  EXPECT_NEAR(st.f_max_mean, h.f_max, 1e-12 * h.f_max);
  EXPECT_LT(st.f_max_std, 1e-6 * h.f_max);  // √(E[F²] − E[F]²) of a constant: rounding only
  EXPECT_EQ(st.multi_contact_probability, 0.0);
}

TEST(SingleContact, LeverArmEffectiveMassInClosedForm) {
  // A subsphere at r from the centre of mass, impact along d ⟂ r: 1/m_eff = 1/m + |r|²/I for an
  // isotropic inertia I; with the full tensor diag(I1, I2, I3), r = a x̂, d = −ẑ: r×d = a ŷ, so
  // 1/m_eff = 1/m + a²/I2; and along r itself there is no lever arm.
  ImpactOptions o = paper_options(test::make_particle({{0.3, 0, 0, 0.5}}));
  const double m = o.mass.mass, I = o.mass.inertia(0, 0), a = 0.3 * 2.5e-3;
  const Eigen::Vector3d r(a, 0, 0), d(0, 0, -1);
  EXPECT_NEAR(effective_mass(contact_body(o), r, d), 1 / (1 / m + a * a / I), 1e-15 * m);
  EXPECT_NEAR(effective_mass(contact_body(o), r, Eigen::Vector3d::UnitX()), m, 1e-15 * m);
  o.effects.rotation = Rotation::full;
  o.mass.inertia = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal() * I;
  EXPECT_NEAR(effective_mass(contact_body(o), r, d), 1 / (1 / m + a * a / (2 * I)), 1e-15 * m);
  o.effects.rotation = Rotation::none;
  EXPECT_EQ(effective_mass(contact_body(o), r, d), m);
  // Off-centre the predicted force is lower by m_eff^(3/5) and the contact longer by m_eff^(2/5).
  o.effects.rotation = Rotation::isotropic;
  o.mass.inertia = Eigen::Matrix3d::Identity() * I;
  const ContactBody b = contact_body(o);
  const SingleContact on = single_contact(b, 1e-3, Eigen::Vector3d::Zero(), d), off = single_contact(b, 1e-3, r, d);
  const double ratio = off.m_eff / on.m_eff;
  EXPECT_NEAR(off.f_max / on.f_max, std::pow(ratio, 0.6), 1e-14);
  EXPECT_NEAR(off.t_contact / on.t_contact, std::pow(ratio, 0.4), 1e-14);
}

TEST(SingleContact, ReachFactorIsTheTrajectoryMaximum) {
  // Brute force: the normalised Hertz impact s'' = −(5/4)·… integrated with RK4 in τ-units. In units
  // of δ_max and δ_max/v0, ds/dt = √(1 − s^(5/2)) up to s = 1, so t(s) follows by quadrature; here
  // the trajectory is integrated directly (x'' = −x^(3/2)·c with c fixed by x_max = 1) and the
  // maximum of (1 + β) s(τ) − 2I₁ β τ taken over 2·10⁵ steps. The step error is ~1e-9.
  const double c = 1.25;  // ½x'² + (2/5)c x^(5/2) = ½ with x_max = 1: c = 5/4
  auto trajectory_max = [&](double beta) {
    double x = 0, v = 1, t = 0, best = 0;
    const double T = hertz_duration_factor(), h = T / 200000;
    auto acc = [&](double xx) { return xx > 0 ? -c * xx * std::sqrt(xx) : 0.0; };
    for (int i = 0; i < 200000; ++i) {
      const double k1x = v, k1v = acc(x);
      const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x);
      const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x);
      const double k4x = v + h * k3v, k4v = acc(x + h * k3x);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      t += h;
      best = std::max(best, (1 + beta) * std::max(0.0, x) - beta * t);  // v0 t / δ_max = t here
    }
    return best;
  };
  EXPECT_NEAR(reach_factor(0.0), 1.0, 1e-15);
  for (double beta : {-0.9, -0.45, -0.2, -0.05, 0.05, 0.2, 0.6, 2.0})
    EXPECT_NEAR(reach_factor(beta), trajectory_max(beta), 1e-7) << beta;
  // A subsphere within the first contact's overlap (β = 0) reaches the wall; beyond it, not.
  SingleContact sc;
  sc.delta_max = 1e-6;
  EXPECT_TRUE(reaches(0.999e-6, sc, 0.0));
  EXPECT_FALSE(reaches(1.001e-6, sc, 0.0));
}

TEST(SingleContact, ExactContactStatisticsAgreeWithMonteCarlo) {
  const Particle ref = generate_regular_particle({}).particle;
  const ImpactOptions o = paper_options(ref);
  const SupportRegions r = support_regions(ref);
  optimize::ContactStatisticsOptions co;
  co.measure = Measure::PaperAngles;
  const auto exact = optimize::contact_statistics(r, o, co);
  EXPECT_NEAR(exact.support.probability_total, 1.0, 1e-12);
  double fsum = 0;
  for (double p : exact.f_max_p) fsum += p;
  EXPECT_NEAR(fsum, 1.0, 1e-12) << "the exact F_max histogram covers its range";
  // 2·10⁵ Monte Carlo directions: the means within 4 standard errors (a fixed seed: this pins
  // one sample, and 4σ leaves room for any reasonable one).
  const std::uint64_t M = 200000;
  const auto mc = optimize::sampled_contact_statistics(ref, o, co, M, 11);
  EXPECT_NEAR(mc.f_max_mean, exact.f_max_mean, 4 * exact.f_max_std / std::sqrt(double(M)));
  EXPECT_NEAR(mc.t_contact_mean, exact.t_contact_mean, 4 * exact.t_contact_std / std::sqrt(double(M)));
  EXPECT_NEAR(mc.f_max_std, exact.f_max_std, 0.02 * exact.f_max_std);
  const double q = exact.multi_contact_probability;
  EXPECT_NEAR(mc.multi_contact_probability, q, 4 * std::sqrt(q * (1 - q) / double(M)));
}

TEST(SingleContact, EngineImpactsOfTheReferenceMatchThePrediction) {
  // 500 impacts of the paper scene (paper angles, seed 3, dt = 1e-7 s): every one in which a single
  // subsphere touched at a time is predicted to 1e-3 in F_max and 2e-3 in T_c (the bars; the
  // second-order turn of the lever arm during the contact costs ~1e-4 and ~1e-3, the step ~1e-5),
  // and the criterion agrees with the simulation on whether a second subsphere touches (measured:
  // no disagreement in 10⁴ impacts of the reference).
  const ImpactOptions o = paper_options(generate_regular_particle({}).particle);
  const ImpactEngine engine(o);
  std::vector<Eigen::Quaterniond> q;
  for (int i = 0; i < 500; ++i) q.push_back(ensemble_orientation(OrientationSampling::paper_angles, 3, i));
  const auto res = run_ensemble(engine, q);
  int single = 0, disagree = 0;
  for (const auto& x : res) {
    ASSERT_TRUE(x.complete);
    disagree += x.multi_contact_predicted != (x.contacts_max >= 2);
    if (x.contacts_max != 1) continue;
    ++single;
    EXPECT_LT(std::abs(x.f_max_single / x.f_max - 1), 1e-3);
    EXPECT_LT(std::abs(x.t_contact_single / x.t_contact - 1), 2e-3);
  }
  EXPECT_GT(single, 300);
  EXPECT_EQ(disagree, 0);
}

}  // namespace qsphere::dem
