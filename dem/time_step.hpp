// The time-step guard: a scene's step against the shortest Hertz contact its particle can have
// and, where damping or friction act on an elastic particle, the Rayleigh time of its smallest
// touching subsphere. SI units (s, m, kg). Thread-safety: pure functions.
#pragma once

#include <cstddef>
#include <string>

#include "dem/impact.hpp"

namespace qsphere::dem {

/// The time scales one impact must resolve.
struct ContactTimeScale {
  /// Shortest single-subsphere Hertz contact time the particle can have, s: over the subspheres
  /// not inside another one, with the materials' E*, the speed v0 and the lowest effective mass
  /// the subsphere can present (1/m + |c_k|²/I_min: its lever arm at most |c_k|).
  double t_contact = 0;
  std::size_t subsphere = 0;  ///< the subsphere that gives it (its index in the particle)
  double radius = 0;          ///< its radius, m
  double effective_mass = 0;  ///< kg
  /// Rayleigh time π r √(ρ/G) / (0.1631 ν + 0.8766) of the smallest touching subsphere, s, for an
  /// elastic particle (0 for a rigid one): the scale LIGGGHTS and Yade users check steps against.
  double t_rayleigh = 0;
};

/// The time scales of `o` (its subspheres, mass, materials and v0). O(N log N), plus O(N) per
/// candidate found buried (at most 256 are tested; past that the next is taken, which can only
/// shorten the time).
ContactTimeScale contact_time_scale(const ImpactOptions& o);

/// The bounds on the steps per shortest contact, t_contact / dt, where the worst F_max error of
/// an impact passes 1 % (refused) and 1e-3 (warned), measured with `qsphere bench dem` against
/// dt = 1e-10 s (docs/physics.md). Elastic (velocity Verlet, second order): 1.75e-2 at 7.7 steps,
/// 6.8e-4 at 38.7 on the paper scene. With damping or friction the half-step velocities make the
/// error first order: 9e-3 at 15.5 steps, 1.2e-3 at 77 (v0 = 1 m/s), 1.4e-3 at 98 (v0 = 10 m/s).
/// The Rayleigh time does not predict it (at dt = 0.21 T_R the error is 2.8x larger at
/// v0 = 10 m/s than at 1 m/s): it is reported, not bounded.
struct TimeStepBounds {
  double refuse_below = 10, warn_below = 30;                         ///< elastic
  double dissipative_refuse_below = 15, dissipative_warn_below = 100;  ///< damping or friction on
  /// Warned above: the errors reach rounding (1e-9) near 1.5e4 steps; more only costs time (an
  /// E in Pa meant as GPa makes each impact ~1e6 steps long).
  double warn_above = 1e5;
};

enum class StepVerdict { ok, warn, refuse };

/// The verdict on a step `dt` (s) for `o`, with the sentence that explains it (empty when ok):
/// the step, the steps per contact, the contact time and what sets it, and the step that would do.
struct TimeStepCheck {
  StepVerdict verdict = StepVerdict::ok;
  double steps_per_contact = 0;
  ContactTimeScale scale;
  std::string message;
};
TimeStepCheck check_time_step(const ImpactOptions& o, double dt, const TimeStepBounds& bounds = {});

/// |ΔE/E| beyond which an impact's energy balance is flagged in the impact summary: six times the
/// worst measured at the warning bounds (plain Verlet, elastic, 38.7 steps: 1.1e-4; damped with
/// friction, 98 steps: 1.6e-4).
inline constexpr double kEnergyErrorFlag = 1e-3;

}  // namespace qsphere::dem
