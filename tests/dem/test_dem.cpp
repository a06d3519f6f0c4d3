// Tests of the DEM impact engine against analytic Hertz impacts (Johnson 1985; Chung & Ooi 2011
// tests 1, 2, 4), conservation laws, hard cases and determinism. SI units throughout.
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_zeta.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dem/coulomb_friction.hpp"
#include "dem/ensemble.hpp"
#include "dem/hertz.hpp"
#include "dem/hertz_endpoint.hpp"
#include "dem/impact.hpp"
#include "dem/orientation.hpp"
#include "dem/viscoelastic.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/model/regular_particle.hpp"
#include "test_support.hpp"

namespace qsphere::dem {
namespace {

constexpr double kPi = std::numbers::pi;
const Material kSilica{71e9, 0.17, 2200};

// A single sphere of radius r (m) at the centre of mass, its own mass and inertia.
ImpactOptions single_sphere(double r, const Material& mat, const Material& wall, double v0, double dt) {
  ImpactOptions o;
  o.spheres = {{Eigen::Vector3d::Zero(), r}};
  o.mass.mass = mat.density * 4.0 / 3.0 * kPi * r * r * r;
  o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * r * r;
  o.particle = mat;
  o.wall = wall;
  o.v0 = v0;
  o.integrator.dt = dt;
  return o;
}

ImpactOptions paper_reference(double dt = 1e-7) {
  const double R = 2.5e-3;
  const ParticleFile ref = generate_regular_particle({});
  ImpactOptions o = single_sphere(R, kSilica, kSilica, 1.0, dt);
  o.spheres.clear();
  for (const auto& s : ref.particle.spheres) o.spheres.push_back({s.centre * R, s.radius * R});
  return o;
}

HertzImpact analytic(const ImpactOptions& o, double R_eff) {
  return hertz_impact(hertz_stiffness(effective_modulus(o.particle, o.wall), R_eff), o.mass.mass, o.v0);
}

TEST(Hertz, DurationFactorMatchesQuadrature) {
  // 2∫₀¹ (1 − x^{5/2})^{-1/2} dx with the endpoint singularity as a QAWS weight (1 − x)^{-1/2}:
  // the remaining factor √((1 − x)/(1 − x^{5/2})) is smooth, so GSL reaches ~1e-13.
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(200);
  gsl_integration_qaws_table* t = gsl_integration_qaws_table_alloc(0.0, -0.5, 0, 0);
  gsl_function f;
  f.function = [](double x, void*) { return x < 1 ? std::sqrt((1 - x) / (1 - std::pow(x, 2.5))) : std::sqrt(0.4); };
  f.params = nullptr;
  double value = 0, err = 0;
  gsl_integration_qaws(&f, 0, 1, t, 1e-14, 1e-13, 200, w, &value, &err);
  gsl_integration_qaws_table_free(t);
  gsl_integration_workspace_free(w);
  EXPECT_NEAR(hertz_duration_factor(), 2 * value, 1e-11);
  EXPECT_NEAR(hertz_duration_factor(), 2.9432751843, 1e-9);
}

// The Hurwitz zeta function ζ(s, a), s ≠ 1, a in (0, 2], by the same recurrence and Euler–Maclaurin
// tail as the engine's ζ(−3/2, ·) but for any s and with std::pow: the reference it is checked
// against, itself checked against closed forms and GSL below.
double hurwitz_zeta(double s, double a) {
  double sum = 0;
  for (int n = 0; n < 10; ++n) sum += std::pow(n + a, -s);
  const double q = a + 10;
  constexpr double b2k_over_fact[] = {1.0 / 12, -1.0 / 720, 1.0 / 30240, -1.0 / 1209600, 1.0 / 47900160};
  double tail = std::pow(q, 1 - s) / (s - 1) + 0.5 * std::pow(q, -s), rising = s;  // s (s+1) … (s+2k−2)
  for (int k = 1; k <= 5; ++k) {
    tail += b2k_over_fact[k - 1] * rising * std::pow(q, -s - 2 * k + 1);
    rising *= (s + 2 * k - 1) * (s + 2 * k);
  }
  return sum + tail;
}

TEST(HertzEndpoint, HurwitzZetaMatchesClosedForms) {
  // ζ(−n, a) = −B_{n+1}(a)/(n+1) (Bernoulli polynomials), ζ(−3/2) = −0.0254852018898330…,
  // ζ(s, 1/2) = (2^s − 1) ζ(s), and GSL's ζ(s, a) for s > 1 (a second implementation). The
  // functions' error is ~1e-13 absolute, from cancelling partial sums (hurwitz_zeta_m32's
  // comment); the tolerance 3e-13 allows that at both arguments of a difference.
  for (double a : {1e-9, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(hurwitz_zeta(0, a), 0.5 - a, 3e-13) << a;
    EXPECT_NEAR(hurwitz_zeta(-1, a), -(a * a - a + 1.0 / 6) / 2, 3e-13) << a;
    EXPECT_NEAR(hurwitz_zeta(-2, a), -(a * a * a - 1.5 * a * a + 0.5 * a) / 3, 3e-13) << a;
    EXPECT_NEAR(hurwitz_zeta(-1.5, a) - hurwitz_zeta(-1.5, a + 1), std::pow(a, 1.5), 3e-13) << a;
    for (double s : {1.5, 2.0, 3.5}) EXPECT_NEAR(hurwitz_zeta(s, a + 1), gsl_sf_hzeta(s, a + 1), 1e-12) << s << " " << a;
  }
  EXPECT_NEAR(hurwitz_zeta(-1.5, 1), -0.025485201889833, 3e-13);
  for (double a = 0.01; a <= 2; a += 0.01) EXPECT_NEAR(hurwitz_zeta_m32(a), hurwitz_zeta(-1.5, a), 3e-13) << a;
  EXPECT_NEAR(hurwitz_zeta(-1.5, 0.5), (std::pow(2, -1.5) - 1) * hurwitz_zeta(-1.5, 1), 3e-13);
}

TEST(HertzEndpoint, SampledSumMissesTheZetaTerm) {
  // f(τ) = τ^(3/2) e^(−τ): h Σₙ f((n + a) h) − Γ(5/2) = ζ(−3/2, a) h^(5/2) + O(h^(7/2)) (the
  // smooth factor's slope −1 gives the next term, −ζ(−5/2, a) h^(7/2), |ζ(−5/2, a)| < 0.01). At
  // h = 0.01 that is < 1e-9, far under the tolerance 2e-3 h^(5/2) = 2e-8; the sum's rounding is
  // ~1e-13.
  const double h = 0.01;
  for (double a : {0.05, 0.3, 0.5, 0.8, 1.0}) {
    double sum = 0;
    for (int n = 0; n < 10000; ++n) {
      const double tau = (n + a) * h;
      sum += h * tau * std::sqrt(tau) * std::exp(-tau);
    }
    const double missed = sum - std::tgamma(2.5);
    EXPECT_NEAR(missed, hurwitz_zeta(-1.5, a) * std::pow(h, 2.5), 2e-3 * std::pow(h, 2.5)) << a;
    // The engine's impulse for F = K (rate τ)^(3/2) e^(−τ) (K = 2, rate = 3): the brute-force
    // sum's excess, K rate^(3/2) times the one above, within the same relative tolerance.
    const double K = 2, rate = 3, scale = K * rate * std::sqrt(rate);
    EXPECT_NEAR(hertz_endpoint_impulse(K, rate, a, h), scale * missed, scale * 2e-3 * std::pow(h, 2.5)) << a;
  }
}

TEST(Hertz, PaperSphereGivesPublishedFiveDigits) {
  // The paper's single sphere at its dt = 1e-7 s: F_max = 32.203 N and T_c = 16.450 µs to five
  // significant digits, as the analytic 32.2028 N and 16.4505 µs.
  const ImpactOptions o = single_sphere(2.5e-3, kSilica, kSilica, 1.0, 1e-7);
  const HertzImpact a = analytic(o, 2.5e-3);
  EXPECT_NEAR(a.f_max, 32.2028, 1e-4);
  EXPECT_NEAR(a.t_contact * 1e6, 16.4505, 1e-4);
  EXPECT_NEAR(effective_modulus(kSilica, kSilica) / 1e9, 36.55, 0.01);
  const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(r.f_max, 32.203, 5e-4);
  EXPECT_NEAR(r.t_contact * 1e6, 16.450, 5e-4);
  EXPECT_EQ(r.contacts_max, 1);
  EXPECT_EQ(r.contact_phases, 1);
  EXPECT_TRUE(r.complete);
}

TEST(Hertz, FineStepWithinOnePpmAndSecondOrder) {
  const ImpactOptions base = single_sphere(2.5e-3, kSilica, kSilica, 1.0, 1e-7);
  const HertzImpact a = analytic(base, 2.5e-3);
  std::vector<double> ef, et;
  for (double dt : {4e-8, 2e-8, 1e-8, 1e-9}) {
    ImpactOptions o = base;
    o.integrator.dt = dt;
    const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
    ef.push_back(std::abs(r.f_max / a.f_max - 1));
    et.push_back(std::abs(r.t_contact / a.t_contact - 1));
  }
  EXPECT_LE(ef.back(), 1e-6);
  EXPECT_LE(et.back(), 1e-6);
  // Velocity Verlet is second order: each halving of dt divides the duration error by ~4. (The
  // sampled peak force also converges, but not monotonically: where the samples fall on the
  // peak varies with dt.)
  for (int i = 0; i + 1 < 3; ++i) EXPECT_NEAR(std::log2(et[i] / et[i + 1]), 2.0, 0.3) << "dt step " << i;
}

TEST(ChungOoi, Test1TwoIdenticalSpheresGlassAndLimestone) {
  // Two identical spheres R = 0.01 m meeting at 10 m/s: the relative motion is one body of the
  // reduced mass m/2 with R* = R/2 and E* = E/(2(1 − ν²)), which is what the engine integrates
  // for a subsphere of radius R/2 and mass m/2 against a wall of the same material.
  for (const Material& mat : {Material{4.8e10, 0.20, 2800}, Material{2.0e10, 0.25, 2500}}) {
    const double R = 0.01, m = mat.density * 4.0 / 3.0 * kPi * R * R * R;
    ImpactOptions o = single_sphere(R / 2, mat, mat, 10.0, 0);
    o.mass.mass = m / 2;
    o.integrator.auto_fraction = 1.0 / 2000;  // errors ~(π/2000)²/24 ≈ 1e-7
    const HertzImpact a = analytic(o, R / 2);
    const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
    EXPECT_NEAR(r.f_max / a.f_max, 1, 1e-6);
    EXPECT_NEAR(r.t_contact / a.t_contact, 1, 1e-6);
    EXPECT_NEAR(r.restitution, 1, 1e-6);
  }
}

TEST(ChungOoi, Test2SphereOnRigidPlaneAluminiumAndMagnesium) {
  for (const Material& mat : {Material{7.0e10, 0.33, 2699}, Material{4.0e10, 0.35, 1800}}) {
    Material rigid;
    rigid.rigid = true;
    ImpactOptions o = single_sphere(0.1, mat, rigid, 0.2, 0);
    o.integrator.auto_fraction = 1.0 / 2000;
    EXPECT_DOUBLE_EQ(effective_modulus(mat, rigid), mat.E / (1 - mat.nu * mat.nu));
    const HertzImpact a = analytic(o, 0.1);
    const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
    EXPECT_NEAR(r.f_max / a.f_max, 1, 1e-6);
    EXPECT_NEAR(r.t_contact / a.t_contact, 1, 1e-6);
  }
}

// The dimensionless Tsuji contact x'' = −x^(3/2) − α x^(1/4) x' from x = 0, x' = 1, by classical
// RK4 in time at step h until x returns to 0 (linear interpolation in the last step): the brute
// force the scale-invariant solver is checked against. Its error is set by the δ^(1/4) onset
// singularity (order 1.3-2): ≤ 2.6e-8 at h = 1e-5, ≤ 6.2e-9 at h = 5e-6 (measured).
double restitution_in_time(double alpha, double h) {
  auto acc = [alpha](double x, double v) {
    return x <= 0 ? 0.0 : -x * std::sqrt(x) - alpha * std::sqrt(std::sqrt(x)) * v;
  };
  double x = 0, v = 1;
  for (int i = 0; i < 100'000'000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x),
                 vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && xn <= 0) return -(v + x / (x - xn) * (vn - v));
    x = xn;
    v = vn;
  }
  return 0;
}

TEST(Viscoelastic, RestitutionAgreesWithFineTimeSteppingInTime) {
  // Tolerance 1e-8: the brute force's own error at h = 5e-6 (measured ≤ 6.2e-9, halving the step
  // from 1e-5 cuts it 2-4×) plus the solver's (≤ 1e-10).
  for (double alpha : {1e-3, 0.1, 0.5, 1.0, 1.5, 2.0})
    EXPECT_NEAR(tsuji_restitution(alpha), restitution_in_time(alpha, 5e-6), 1e-8)
        << "alpha " << alpha;
  // Past the bottleneck: e ≈ 3.1e-8 after a creep of 120 time units (1.2e7 brute-force steps);
  // relative 1e-6 (measured 1e-7 at h = 1e-5).
  EXPECT_NEAR(tsuji_restitution(2.2) / restitution_in_time(2.2, 1e-5), 1, 1e-6);
}

TEST(Viscoelastic, WeakDampingLosesPiOverRootFiveTimesAlpha) {
  // First order: 1 − e = α ∫ x^(1/4) x'² dt over the undamped contact = (π/√5) α (a Beta
  // integral). The next term is ≈ −0.70 α relative (measured), so 1e-3 relative at α = 1e-4
  // and 1e-2 at 1e-3 leave a margin of ten; at α = 1e-7 the series itself is in use.
  const double k = kPi / std::sqrt(5.0);
  EXPECT_EQ(tsuji_restitution(0.0), 1.0);
  EXPECT_NEAR((1 - tsuji_restitution(1e-7)) / (k * 1e-7), 1,
              1e-8);  // 1 − e to the rounding of 1 − 1.4e-7
  EXPECT_NEAR((1 - tsuji_restitution(1e-4)) / (k * 1e-4), 1, 1e-3);
  EXPECT_NEAR((1 - tsuji_restitution(1e-3)) / (k * 1e-3), 1, 1e-2);
  EXPECT_GT((1 - tsuji_restitution(1e-3)) / (k * 1e-3), 1 - 1e-3);  // not the series: it bends
  EXPECT_LT((1 - tsuji_restitution(1e-3)) / (k * 1e-3), 1 - 1e-4);
}

TEST(Viscoelastic, FromRootFiveTheParticleNeverLeavesAndBelowItEVanishesEssentially) {
  // In the scale-invariant variables the rebound has a fixed point iff α ≥ √5: the particle
  // creeps back for ever (e = 0). Just below, the rebound passes a saddle-node bottleneck:
  // ln e = −5π/√(10√5 δ) + O(1), δ = √5 − α. Tolerance 0.5 on ln e: the O(1) term is measured
  // at 0.11, 0.035 and 0.011 (δ = 1e-2, 1e-3, 1e-4); an α_c off by 1e-5 would move ln e at
  // δ = 1e-4 by 17.
  const double root5 = std::sqrt(5.0), C = 5 * kPi / std::sqrt(10 * root5);
  EXPECT_EQ(tsuji_restitution(root5), 0.0);
  EXPECT_EQ(tsuji_restitution(3.0), 0.0);
  EXPECT_EQ(tsuji_restitution(1e6), 0.0);
  for (double d : {1e-2, 1e-3, 1e-4})
    EXPECT_NEAR(std::log(tsuji_restitution(root5 - d)), -C / std::sqrt(d), 0.5) << d;
  EXPECT_EQ(tsuji_restitution(std::nextafter(root5, 0.0)), 0.0);  // e below the smallest double
  // Monotone on a fine grid, which the calibration's bisection relies on.
  double previous = 1;
  for (double alpha = 1e-2; alpha < root5; alpha += 1e-2) {
    const double e = tsuji_restitution(alpha);
    EXPECT_LE(e, previous) << alpha;
    previous = e;
  }
}

TEST(Viscoelastic, CalibrationReproducesEveryRestitutionDownToTheSmallestDouble) {
  // Bisection to 1e-12 relative in α: ln e moves by at most 2e7 per unit α (at e = 1e-300), so
  // |Δ ln e| ≤ 1e-9 + 1e-7 |ln e| (measured 1e-5 at e = 1e-300, ≤ 5e-10 from 1e-10 up).
  for (double e : {1e-300, 1e-100, 1e-10, 0.1, 0.5, 0.8, 0.9, 0.99, 0.99999}) {
    const double alpha = tsuji_alpha(e);
    EXPECT_GT(alpha, 0.0);
    EXPECT_LT(alpha, std::sqrt(5.0));
    EXPECT_NEAR(std::log(tsuji_restitution(alpha)), std::log(e),
                1e-9 + 1e-7 * std::abs(std::log(e)))
        << "e " << e;
  }
  // The smallest positive double (the fuzzer's 1e-300 once took 23 s): α within 2e-5 of √5.
  const double tiniest = tsuji_alpha(std::numeric_limits<double>::denorm_min());
  EXPECT_LT(tiniest, std::sqrt(5.0));
  EXPECT_GT(tiniest, std::sqrt(5.0) - 3e-5);
  // Within 1e-5 of 1 the first-order result: α = (1 − e) √5/π.
  EXPECT_DOUBLE_EQ(tsuji_alpha(1 - 1e-6), (1 - (1 - 1e-6)) * std::sqrt(5.0) / kPi);
  EXPECT_EQ(tsuji_alpha(1.0), 0.0);
  EXPECT_THROW(tsuji_alpha(0.0), qsphere::InputError);
  EXPECT_THROW(tsuji_alpha(-0.5), qsphere::InputError);
  EXPECT_THROW(tsuji_alpha(1.1), qsphere::InputError);
  EXPECT_THROW(tsuji_alpha(std::numeric_limits<double>::quiet_NaN()), qsphere::InputError);
  EXPECT_THROW(tsuji_restitution(-1.0), qsphere::InputError);
}

TEST(Viscoelastic, ReboundGivesTargetRestitutionAtAnySpeed) {
  // Tsuji's form makes e independent of v0; the engine's e differs from the target only by the
  // integration error. The δ^(1/4) onset singularity limits Verlet to order ~1.2 here: measured
  // ~1e-5 at 1/5000 of the contact time.
  for (double e : {0.3, 0.8}) {
    for (double v0 : {0.1, 1.0, 10.0}) {
      ImpactOptions o = single_sphere(2.5e-3, kSilica, kSilica, v0, 0);
      o.effects.damping = Damping::viscoelastic;
      o.effects.restitution = e;
      o.integrator.auto_fraction = 1.0 / 5000;
      const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
      EXPECT_NEAR(r.restitution, e, 2e-5) << "e " << e << " v0 " << v0;
      // The balance books the damping's work per half kick; what remains is the Hertz
      // integration error (see Conservation below), far under 1e-5 at this step.
      EXPECT_LE(std::abs(r.energy_error), 1e-5);
    }
  }
}

ImpactResult oblique(double vt, double vn, double mu) {
  // Chung & Ooi test 4: alumina sphere R = 2.5 mm on an alumina wall, μ = 0.092.
  const Material alumina{3.8e11, 0.23, 4000};
  ImpactOptions o = single_sphere(2.5e-3, alumina, alumina, vn, 0);
  o.effects.tangential = Tangential::coulomb;
  o.effects.friction = mu;
  o.integrator.auto_fraction = 1.0 / 2000;
  o.v_tangential = Eigen::Vector2d(vt, 0);
  return simulate_impact(o, Eigen::Quaterniond::Identity());
}

TEST(CoulombFriction, GrossSlidingMatchesRigidBodyImpulse) {
  // Above tan θ = 7μ(1 + e)/2 the sphere slides throughout: Δv_t = −μ(1 + e) v_n and
  // ω R = (5/2) μ (1 + e) v_n with e = 1 (no damping). Tolerance 2e-3: the tangential spring
  // sticks for the first few steps before the Coulomb limit takes over.
  const double vn = 3.9, mu = 0.092, R = 2.5e-3;
  const ImpactResult r = oblique(3 * vn, vn, mu);
  EXPECT_NEAR(r.v.x(), 3 * vn - 2 * mu * vn, 2e-3 * 2 * mu * vn);
  EXPECT_NEAR(r.w.y() * R, 5 * mu * vn, 2e-3 * 5 * mu * vn);  // friction at the bottom spins it +y
  EXPECT_NEAR(r.restitution, 1, 1e-3);
  // The friction work is booked as applied; what is left is the endpoint-corrected Hertz error of
  // one contact (measured < 1e-12 here; ≤ 1e-10 over the speeds of the Conservation test).
  EXPECT_LE(std::abs(r.energy_error), 1e-10);
}

TEST(CoulombFriction, SmallAngleSticksAndOnlyDissipates) {
  // Far below the sliding threshold the contact sticks: the tangential impulse stays well inside
  // the Coulomb bound μ(1 + e) m v_n, the spin stays below the sliding value, the outcome barely
  // depends on μ (only the unloading at the very end, where F_n → 0, can slip), and friction
  // never adds energy.
  const double vn = 3.9, R = 2.5e-3, vt = 0.02 * vn;
  const ImpactResult r = oblique(vt, vn, 0.092), stuck = oblique(vt, vn, 10.0);
  EXPECT_LT(std::abs(r.v.x() - vt), 0.5 * 2 * 0.092 * vn);
  EXPECT_LT(std::abs(r.w.y()) * R, 5 * 0.092 * vn);
  EXPECT_NEAR(r.v.x(), stuck.v.x(), 0.05 * vt);
  EXPECT_NEAR(r.w.y(), stuck.w.y(), 0.05 * vt / R);
  const double E0 = 0.5 * (vt * vt + vn * vn);  // per unit mass; I/m = 2/5 R²
  for (const ImpactResult& x : {r, stuck}) {
    EXPECT_LE(0.5 * x.v.squaredNorm() + 0.5 * 0.4 * R * R * x.w.squaredNorm(), E0 * (1 + 1e-9));
    EXPECT_LE(std::abs(x.energy_error), 1e-9);
  }
}

TEST(Conservation, ReferenceParticleEnergyWithinOnePpmAtPaperStep) {
  // Velocity Verlet conserves a shadow energy for smooth forces, but F = K δ^(3/2) is not smooth
  // at δ = 0: plain Verlet leaves an O(dt^(5/2)) energy error at each contact onset and
  // separation (measured on 1e4 impacts at 1e-7 s: max 6.1e-6). The endpoint correction removes
  // that term: measured max 3.8e-8 at 1e-7 s, 3.8e-9 at 5e-8 s over the same 1e4 impacts, so
  // 1e-6 holds with a 25x margin.
  auto energy_errors = [](double dt, bool correct) {
    ImpactOptions o = paper_reference(dt);
    o.integrator.endpoint_correction = correct;
    const ImpactEngine engine(o);
    std::vector<double> e;
    int multi = 0;
    for (std::uint64_t i = 0; i < 300; ++i) {
      const ImpactResult r = engine.run(ensemble_orientation(OrientationSampling::uniform, 7, i));
      EXPECT_TRUE(r.complete);
      e.push_back(std::abs(r.energy_error));
      multi += r.contacts_max > 1;
    }
    EXPECT_GT(multi, 10);  // the ensemble does exercise multiple contacts
    std::sort(e.begin(), e.end());
    return e;
  };
  const auto coarse = energy_errors(1e-7, true), fine = energy_errors(5e-8, true);
  EXPECT_LE(coarse.back(), 1e-6);
  // Corrected, the leading term left is O(dt^(7/2)); the median falls by more than 2^3.
  EXPECT_GT(std::log2(coarse[150] / fine[150]), 3.0);
  // Plain Verlet: halving dt divides the typical (median) error by 2^(5/2) ≈ 5.7. The median of
  // 300 varies with where the steps fall; ±0.5 keeps orders 2 and 3 out.
  const auto plain = energy_errors(1e-7, false), plain_fine = energy_errors(5e-8, false);
  EXPECT_GT(plain.back(), 1e-6);
  EXPECT_NEAR(std::log2(plain[150] / plain_fine[150]), 2.5, 0.5);
}

TEST(Conservation, SingleSphereEndpointCorrectionLeavesHigherOrderOnly) {
  // Head-on, one contact: the energy error is the two ends' alone. Plain Verlet: ~3e-6 at
  // 1e-7 s and order 5/2; corrected: ~1e-10, below 1e-9 for v0 anywhere in [0.9, 1.1] m/s (where
  // the separation falls in its step varies with v0), and the peak force keeps five digits.
  double plain_max = 0, corrected_max = 0;
  for (int i = 0; i < 20; ++i) {
    ImpactOptions o = single_sphere(2.5e-3, kSilica, kSilica, 0.9 + 0.01 * i, 1e-7);
    corrected_max = std::max(corrected_max, std::abs(simulate_impact(o, Eigen::Quaterniond::Identity()).energy_error));
    o.integrator.endpoint_correction = false;
    plain_max = std::max(plain_max, std::abs(simulate_impact(o, Eigen::Quaterniond::Identity()).energy_error));
  }
  EXPECT_GT(plain_max, 1e-6);
  EXPECT_LT(corrected_max, 1e-9);
  const ImpactResult r = simulate_impact(single_sphere(2.5e-3, kSilica, kSilica, 1.0, 1e-7), Eigen::Quaterniond::Identity());
  EXPECT_NEAR(r.f_max, 32.203, 5e-4);
}

TEST(Conservation, DumbbellLandingFlatGivesTwiceTheForce) {
  // Two equal subspheres touching the wall at the same instant: each carries half the mass, so
  // the force is twice that of one sphere of radius r with mass m/2 and the duration is its.
  const double r = 1e-3, a = 1.5e-3;
  ImpactOptions o = single_sphere(r, kSilica, kSilica, 1.0, 1e-9);
  o.spheres = {{Eigen::Vector3d(a, 0, 0), r}, {Eigen::Vector3d(-a, 0, 0), r}};
  o.mass.mass *= 2;
  o.mass.inertia = Eigen::Vector3d(1e-10, 2e-10, 2e-10).asDiagonal();
  o.effects.rotation = Rotation::full;
  const ImpactResult two = simulate_impact(o, Eigen::Quaterniond::Identity());
  ImpactOptions one = single_sphere(r, kSilica, kSilica, 1.0, 1e-9);
  const ImpactResult single = simulate_impact(one, Eigen::Quaterniond::Identity());
  EXPECT_EQ(two.contacts_max, 2);
  EXPECT_EQ(two.contacts_distinct, 2);
  // Same motion in exact arithmetic; both sides integrate it with the same steps.
  EXPECT_NEAR(two.f_max / (2 * single.f_max), 1, 1e-12);
  EXPECT_NEAR(two.t_contact / single.t_contact, 1, 1e-12);
  EXPECT_EQ(two.w.norm(), 0.0);
}

TEST(HardCases, LaterContactOnsetLocatedWithinTheStep) {
  // A tilted dumbbell: the second ball meets the wall mid-impact. Its onset is interpolated, so
  // t_contact converges at second order; with a coarse and a fine step the results agree to
  // the expected O(dt²).
  const double r = 1e-3, a = 1.5e-3;
  auto run = [&](double dt) {
    ImpactOptions o = single_sphere(r, kSilica, kSilica, 1.0, dt);
    o.spheres = {{Eigen::Vector3d(a, 0, 0), r}, {Eigen::Vector3d(-a, 0, 0), r}};
    o.mass.mass *= 2;
    const Eigen::Quaterniond tilt(Eigen::AngleAxisd(2e-3, Eigen::Vector3d::UnitY()));
    return simulate_impact(o, tilt);
  };
  const ImpactResult c = run(1e-8), f = run(1e-9);
  EXPECT_EQ(f.contacts_distinct, 2);
  EXPECT_NEAR(c.t_contact / f.t_contact, 1, 1e-3);
  EXPECT_NEAR(c.f_max / f.f_max, 1, 1e-3);
  EXPECT_LE(std::abs(f.energy_error), 1e-8);  // measured 2e-9 at dt = 1e-9 s
}

// Two balls on a rod, inertia that of point masses: a tilted landing on ball A stops the centre
// (J = m v0 at arm a with I = m a²) and sets the rod spinning, so ball B lands later, alone.
ImpactOptions rocking_rod(double rb) {
  const double r = 1e-3, a = 4e-3;
  ImpactOptions o = single_sphere(r, kSilica, kSilica, 1.0, 1e-8);
  o.spheres = {{Eigen::Vector3d(a, 0, 0), r}, {Eigen::Vector3d(-a, 0, 0), rb}};
  o.mass.mass *= 2;
  o.mass.inertia = Eigen::Matrix3d::Identity() * o.mass.mass * a * a;
  o.integrator.max_time = 5e-3;  // the second landing can take ~0.6 ms
  return o;
}
const Eigen::Quaterniond kTilt(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));

TEST(HardCases, RockingRodHasTwoContactPhases) {
  const ImpactResult r = simulate_impact(rocking_rod(1e-3), kTilt);
  EXPECT_EQ(r.contact_phases, 2);
  EXPECT_EQ(r.contacts_max, 1);
  EXPECT_EQ(r.contacts_distinct, 2);
  // The free flight between the phases (the rod turning through ~0.1 rad at v0/a) is excluded.
  EXPECT_LT(r.t_in_contact, 0.5 * r.t_contact);
  // Point-mass rod, elastic: after both landings the centre leaves at v0 and the spin is gone
  // (to the small Hertz deviations from instantaneous impulses).
  EXPECT_NEAR(r.v.z(), 1.0, 2e-2);
  // Two single-ball contacts, each endpoint-corrected (measured < 1e-12; bound as one sphere's).
  EXPECT_LE(std::abs(r.energy_error), 1e-10);
}

TEST(Candidates, ShortcutsMatchBruteForceExactly) {
  // The candidate list, the skin and the early end (exact orbit test for constant ω, bounds for
  // the full tensor) against testing every subsphere every step up to the time limit: the same
  // contacts are summed in the same order, so the results must be bit-identical.
  auto check = [](ImpactOptions o, const Eigen::Quaterniond& q, const char* what) {
    const ImpactResult fast = simulate_impact(o, q);
    o.integrator.brute_force = true;
    const ImpactResult brute = simulate_impact(o, q);
    EXPECT_TRUE(fast.complete && brute.complete) << what;
    EXPECT_EQ(fast.f_max, brute.f_max) << what;
    EXPECT_EQ(fast.t_contact, brute.t_contact) << what;
    EXPECT_EQ(fast.t_in_contact, brute.t_in_contact) << what;
    EXPECT_EQ(fast.contact_phases, brute.contact_phases) << what;
    EXPECT_EQ(fast.contacts_max, brute.contacts_max) << what;
    EXPECT_EQ(fast.contacts_distinct, brute.contacts_distinct) << what;
    EXPECT_EQ(fast.v, brute.v) << what;
    EXPECT_EQ(fast.w, brute.w) << what;
    EXPECT_LT(fast.steps, brute.steps) << what;  // the early end does end early
  };
  // Rocking rods with unequal balls keep spinning after the second landing.
  check(rocking_rod(0.7e-3), kTilt, "rocking rod");
  ImpactOptions full = rocking_rod(0.7e-3);
  full.effects.rotation = Rotation::full;
  full.mass.inertia = Eigen::Vector3d(0.8, 1, 1.1).asDiagonal() * full.mass.inertia(1, 1);
  check(full, kTilt, "rocking rod, full tensor");
  // The reference particle, normal and oblique with friction (strong spin).
  ImpactOptions ref = paper_reference();
  ref.integrator.max_time = 2e-4;
  ImpactOptions spin = ref;
  spin.v_tangential = Eigen::Vector2d(2.0, 0.5);
  spin.effects.tangential = Tangential::coulomb;
  spin.effects.friction = 0.5;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const auto q = ensemble_orientation(OrientationSampling::uniform, 13, i);
    check(ref, q, "reference");
    check(spin, q, "reference, oblique with friction");
  }
}

TEST(HardCases, HundredThousandSubspheres) {
  // N = 1e5: placement and candidate lists are O(N) once; the impact itself touches a few.
  const Particle p = test::random_particle(5, 100000, 0.01, 0.05);
  ImpactOptions o = paper_reference();
  o.spheres.clear();
  for (const auto& s : p.spheres) o.spheres.push_back({s.centre * 2.5e-3, s.radius * 2.5e-3});
  const ImpactResult r = ImpactEngine(o).run(Eigen::Quaterniond::Identity());
  EXPECT_TRUE(r.complete);
  EXPECT_GE(r.contacts_max, 1);
  EXPECT_LE(std::abs(r.energy_error), 1e-6);  // the bar at dt = 1e-7 s (measured 1.1e-9)
}

TEST(Effects, FullTensorOfASphereEqualsIsotropic) {
  ImpactOptions o = paper_reference();
  const ImpactEngine iso(o);
  o.effects.rotation = Rotation::full;
  const ImpactEngine full(o);
  for (std::uint64_t i = 0; i < 20; ++i) {
    const auto q = ensemble_orientation(OrientationSampling::uniform, 3, i);
    const ImpactResult a = iso.run(q), b = full.run(q);
    // Same motion: the full path's ω = R I⁻¹ Rᵀ L and midpoint orientation differ from L/I only by
    // rounding, which grows over ~220 steps to well under 1e-9.
    EXPECT_NEAR(a.f_max, b.f_max, 1e-9 * a.f_max);
    EXPECT_NEAR(a.t_contact, b.t_contact, 1e-9 * a.t_contact);
  }
}

TEST(Effects, GravityKeepsTheEnergyBalance) {
  ImpactOptions o = single_sphere(2.5e-3, kSilica, kSilica, 1.0, 1e-8);
  o.effects.gravity = true;
  const ImpactResult r = simulate_impact(o, Eigen::Quaterniond::Identity());
  EXPECT_TRUE(r.complete);
  EXPECT_LE(std::abs(r.energy_error), 1e-6);
  // Gravity adds ~m g to the peak force, tiny beside 32 N.
  EXPECT_NEAR(r.f_max, 32.2028, 0.01);
}

TEST(Determinism, SameResultsAtAnyThreadCount) {
  const ImpactEngine engine(paper_reference());
  std::vector<Eigen::Quaterniond> q;
  for (std::uint64_t i = 0; i < 400; ++i) q.push_back(ensemble_orientation(OrientationSampling::paper_angles, 11, i));
  std::vector<ImpactResult> one, two;
  tbb::task_arena(1).execute([&] { one = run_ensemble(engine, q); });
  tbb::task_arena(2).execute([&] { two = run_ensemble(engine, q); });
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].f_max, two[i].f_max);
    EXPECT_EQ(one[i].t_contact, two[i].t_contact);
    EXPECT_EQ(one[i].v, two[i].v);
    EXPECT_EQ(one[i].steps, two[i].steps);
  }
}

TEST(Orientation, UniformIsHaarAndPaperAnglesFaceTheWall) {
  // E[(R e)_z] = 0 and E[(R e)_z²] = 1/3 for Haar rotations; 4e4 samples: σ ≈ 0.003 and 0.0015.
  double m1 = 0, m2 = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const double z = (ensemble_orientation(OrientationSampling::uniform, 2, i) * Eigen::Vector3d(0.6, 0, 0.8)).z();
    m1 += z / n;
    m2 += z * z / n;
  }
  EXPECT_NEAR(m1, 0, 0.015);
  EXPECT_NEAR(m2, 1.0 / 3.0, 0.008);
  const Eigen::Quaterniond q = paper_angles_rotation(1.0, 2.0);
  const Eigen::Vector3d d(std::sin(1.0) * std::cos(2.0), std::sin(1.0) * std::sin(2.0), std::cos(1.0));
  EXPECT_NEAR((q * d - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-14);
}

TEST(Orientation, RotationToMinusZIsEigensShortestArcAndExactNearTheAntipode) {
  // Away from d = +z the written-out formula is Eigen's FromTwoVectors, bit for bit (the
  // impact files' orientation columns depend on it).
  for (int i = 0; i < 2000; ++i) {
    const double phi = std::numbers::pi * qsphere::counter_uniform(5, 1, 2 * i),
                 psi = 2 * std::numbers::pi * qsphere::counter_uniform(5, 1, 2 * i + 1);
    const Eigen::Vector3d d(std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi));
    const Eigen::Quaterniond eigen = Eigen::Quaterniond::FromTwoVectors(d, -Eigen::Vector3d::UnitZ());
    const Eigen::Quaterniond ours = rotation_to_minus_z(d);
    ASSERT_EQ(ours.coeffs(), eigen.coeffs()) << "phi " << phi << " psi " << psi;
  }
  // Within 1.4e-6 rad of +z (Eigen's SVD branch, off by up to φ there): a unit quaternion taking
  // d to −z to rounding (|q d + z| ≤ a few ε: the axis is exactly ⟂ to d and z, the angle's gap
  // to π from atan2, not from c = −cos φ, which is −1 below φ ≈ 1e-8). 1e-160: the cross
  // product's squares underflow. (Just above 1.4e-6 Eigen's formula, kept for the bytes, loses
  // ε/φ² to the cancellation in 1 + c: |q| − 1 ≈ 5e-6 there, 1e-10 at φ = 1e-3; the engine
  // normalises q.)
  for (double phi : {0.0, 1e-300, 1e-160, 1e-12, 1e-9, 3e-7, 1.3e-6}) {
    for (double psi : {0.0, 1.0, 2.5, 4.0}) {
      const Eigen::Vector3d d(std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi));
      const Eigen::Quaterniond q = rotation_to_minus_z(d);
      // |q| − 1: a hypot, a division and two sin/cos of one rounding each: a few ε.
      EXPECT_NEAR(q.norm(), 1, 4 * std::numeric_limits<double>::epsilon());
      EXPECT_LT((q * d + Eigen::Vector3d::UnitZ()).norm(), 1e-15) << "phi " << phi << " psi " << psi;
    }
  }
}

TEST(InvalidInput, EngineRejectsNonsense) {
  ImpactOptions o = single_sphere(2.5e-3, kSilica, kSilica, 1.0, 1e-7);
  auto bad = [&](auto edit) {
    ImpactOptions b = o;
    edit(b);
    EXPECT_THROW(ImpactEngine{b}, qsphere::InputError);
  };
  bad([](ImpactOptions& b) { b.particle.nu = 0.5; });
  bad([](ImpactOptions& b) { b.wall.E = 0; });
  bad([](ImpactOptions& b) { b.v0 = 0; });
  bad([](ImpactOptions& b) { b.mass.mass = -1; });
  bad([](ImpactOptions& b) { b.spheres.clear(); });
  bad([](ImpactOptions& b) { b.spheres[0].radius = 0; });
  bad([](ImpactOptions& b) { b.mass.inertia(0, 1) = 1; });
  bad([](ImpactOptions& b) {
    b.effects.tangential = Tangential::coulomb;
    b.effects.friction = 0.3;
    b.effects.rotation = Rotation::none;
  });
  bad([](ImpactOptions& b) {  // even without friction force: the combination is refused at set-up
    b.effects.tangential = Tangential::coulomb;
    b.effects.rotation = Rotation::none;
  });
  bad([](ImpactOptions& b) {
    b.effects.damping = Damping::viscoelastic;
    b.effects.restitution = 0;
  });
}

}  // namespace
}  // namespace qsphere::dem
