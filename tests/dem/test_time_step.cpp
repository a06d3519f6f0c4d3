// Tests of the time-step guard (dem/time_step.hpp): the contact and Rayleigh times against their
// closed forms, which subsphere sets them, and the verdicts at the measured bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "dem/hertz.hpp"
#include "dem/time_step.hpp"

namespace qsphere::dem {
namespace {

// Fused silica on fused silica, one subsphere of radius r (m) at `c`, enveloping-sphere mass of
// R = 2.5 mm (the paper's particle).
ImpactOptions silica(std::vector<Subsphere> spheres, Rotation rotation = Rotation::isotropic) {
  ImpactOptions o;
  o.particle = {71e9, 0.17, 2200, false};
  o.wall = {71e9, 0.17, 0, false};
  o.spheres = std::move(spheres);
  const double R = 2.5e-3;
  o.mass.mass = 2200 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * R * R;
  o.effects.rotation = rotation;
  o.v0 = 1;
  return o;
}

TEST(TimeStep, OneBallAtTheCentreHasHertzsContactTimeAndTheRayleighTimeOfItsRadius) {
  const ImpactOptions o = silica({{Eigen::Vector3d::Zero(), 2.5e-3}});
  const ContactTimeScale c = contact_time_scale(o);
  // Independent closed forms: Johnson's T_c = 2.9432 (5 m v0² / 4K)^(2/5) / v0, E* = E / 2(1 − ν²).
  const double E_eff = 71e9 / (2 * (1 - 0.17 * 0.17));
  const double K = 4.0 / 3.0 * E_eff * std::sqrt(2.5e-3);
  const double T = 2.94328 * std::pow(5 * o.mass.mass / (4 * K), 0.4);
  EXPECT_NEAR(c.t_contact / T, 1, 2e-6);  // 2.94328 is rounded to 6 digits
  EXPECT_DOUBLE_EQ(c.effective_mass, o.mass.mass);  // no lever arm at the centre
  const double G = 71e9 / (2 * 1.17);
  EXPECT_NEAR(c.t_rayleigh, std::numbers::pi * 2.5e-3 * std::sqrt(2200 / G) / (0.1631 * 0.17 + 0.8766), 1e-18);
}

TEST(TimeStep, ALeverArmLowersTheEffectiveMassAndShortensTheContact) {
  const double d = 2e-3, r = 5e-4;
  for (const Rotation rot : {Rotation::none, Rotation::isotropic, Rotation::full}) {
    const ImpactOptions o = silica({{Eigen::Vector3d(d, 0, 0), r}}, rot);
    const ContactTimeScale c = contact_time_scale(o);
    const double I = 0.4 * o.mass.mass * 2.5e-3 * 2.5e-3;
    const double m_eff = rot == Rotation::none ? o.mass.mass : 1 / (1 / o.mass.mass + d * d / I);
    EXPECT_NEAR(c.effective_mass / m_eff, 1, 1e-14);
    const double K = hertz_stiffness(71e9 / (2 * (1 - 0.17 * 0.17)), r);
    EXPECT_NEAR(c.t_contact / hertz_impact(K, m_eff, 1).t_contact, 1, 1e-14);
  }
}

TEST(TimeStep, ABuriedSubsphereSetsNeitherTheContactNorTheRayleighTime) {
  // With a small moment of inertia the lever arm dominates the effective mass, and a ball inside
  // another but farther from the centre would have the shorter contact (0.27 of its
  // container's): it cannot touch the wall, so the container sets it.
  ImpactOptions o = silica({{Eigen::Vector3d(1e-4, 0, 0), 1e-3}, {Eigen::Vector3d(6e-4, 0, 0), 4.9e-4}}, Rotation::full);
  o.mass.inertia = Eigen::Matrix3d::Identity() * 1e-13;
  ImpactOptions container = o, small = o;
  container.spheres.pop_back();
  small.spheres.erase(small.spheres.begin());
  ASSERT_LT(contact_time_scale(small).t_contact, 0.5 * contact_time_scale(container).t_contact) << "alone, it would set it";
  const ContactTimeScale c = contact_time_scale(o);
  EXPECT_EQ(c.subsphere, 0u);
  EXPECT_EQ(c.t_contact, contact_time_scale(container).t_contact);
  EXPECT_EQ(c.t_rayleigh, contact_time_scale(container).t_rayleigh);  // the container's radius, not the buried ball's
}

TEST(TimeStep, VerdictsFollowTheMeasuredBounds) {
  // The paper's reference particle has 0.5 mm subspheres on the 2 mm sphere.
  const ImpactOptions o = silica({{Eigen::Vector3d(2e-3, 0, 0), 5e-4}});
  const double t = contact_time_scale(o).t_contact;
  const TimeStepBounds b;
  EXPECT_EQ(check_time_step(o, t / 200).verdict, StepVerdict::ok);
  EXPECT_EQ(check_time_step(o, t / (b.warn_below * 1.01)).verdict, StepVerdict::ok);
  EXPECT_EQ(check_time_step(o, t / (b.warn_below * 0.99)).verdict, StepVerdict::warn);
  EXPECT_EQ(check_time_step(o, t / (b.refuse_below * 1.01)).verdict, StepVerdict::warn);
  const TimeStepCheck refused = check_time_step(o, t / (b.refuse_below * 0.99));
  EXPECT_EQ(refused.verdict, StepVerdict::refuse);
  EXPECT_NE(refused.message.find("fewer than 10"), std::string::npos) << refused.message;
  EXPECT_EQ(check_time_step(o, t / (b.warn_above * 1.01)).verdict, StepVerdict::warn);  // too fine
  // Damping or friction: first-order errors, stricter bounds.
  ImpactOptions damped = o;
  damped.effects.damping = Damping::viscoelastic;
  damped.effects.restitution = 0.8;
  EXPECT_EQ(check_time_step(damped, t / 50).verdict, StepVerdict::warn);
  EXPECT_EQ(check_time_step(damped, t / 12).verdict, StepVerdict::refuse);
  ImpactOptions friction = o;
  friction.effects.tangential = Tangential::coulomb;
  friction.effects.friction = 0.3;
  EXPECT_EQ(check_time_step(friction, t / 50).verdict, StepVerdict::warn);
  EXPECT_EQ(check_time_step(friction, t / 150).verdict, StepVerdict::ok);
}

TEST(TimeStep, ARigidParticleHasNoRayleighTime) {
  ImpactOptions o = silica({{Eigen::Vector3d::Zero(), 2.5e-3}});
  o.particle.rigid = true;
  const ContactTimeScale c = contact_time_scale(o);
  EXPECT_EQ(c.t_rayleigh, 0.0);
  EXPECT_GT(c.t_contact, 0.0);
}

}  // namespace
}  // namespace qsphere::dem
