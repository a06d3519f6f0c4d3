// One normal impact of a rigid multi-sphere particle on the wall z = 0 (normal +z), simulated
// with only the effects asked for. SI units (m, kg, s, N); world frame; quaternions map body to
// world; the body frame's origin is the centre of mass. Thread-safety: an ImpactEngine is
// immutable once built; run() may be called from many threads, each with its own Workspace.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dem/material.hpp"

namespace qsphere::dem {

/// A subsphere of the rigid particle: centre in the body frame (m, about the centre of mass).
struct Subsphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

/// Mass (kg) and inertia tensor about the centre of mass in the body frame (kg·m²).
struct MassProperties {
  double mass = 0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

enum class Damping { none, viscoelastic };  ///< viscoelastic: Tsuji's form set by a restitution
enum class Tangential { none, coulomb };    ///< coulomb: Mindlin spring + Coulomb limit, with history
/// none: the orientation is frozen; isotropic: I = trace/3 as for a sphere (the paper's choice);
/// full: the whole tensor with the gyroscopic terms.
enum class Rotation { none, isotropic, full };

/// The contact effects and body forces of a scene. Normal contact is always Hertz.
struct EffectOptions {
  Damping damping = Damping::none;
  double restitution = 1;  ///< target coefficient for `viscoelastic`, in (0, 1]
  Tangential tangential = Tangential::none;
  double friction = 0;     ///< Coulomb coefficient μ ≥ 0 for `coulomb`
  bool gravity = false;
  Eigen::Vector3d g{0, 0, -9.81};  ///< m/s², used when `gravity`
  Rotation rotation = Rotation::isotropic;
};

struct IntegratorOptions {
  double dt = 1e-7;  ///< fixed step (s); 0 selects `auto`
  /// auto: dt = this fraction of the shortest single-subsphere Hertz contact time at v0 with
  /// the particle's mass (1/200: f_max and t_c to ~1e-5, see `qsphere bench dem`).
  double auto_fraction = 1.0 / 200;
  double max_time = 0;  ///< s; 0 = 50 × the longest single-subsphere contact time
  /// Subtract, at each contact onset and separation, the impulse the sampled Hertz force misses
  /// there (hertz_endpoint.hpp): Verlet's energy error per contact end drops from O(dt^(5/2))
  /// to O(dt^(7/2)). Off: plain velocity Verlet.
  bool endpoint_correction = true;
  /// Test reference: every subsphere is tested every step (no candidate list) and the impact
  /// runs to max_time (no early end), so the shortcuts can be checked against it.
  bool brute_force = false;
};

/// Everything one impact needs: the particle, its mass, both materials, the speed and effects.
struct ImpactOptions {
  std::vector<Subsphere> spheres;  ///< body frame, m
  MassProperties mass;
  Material particle, wall;
  double v0 = 1;  ///< approach speed (m/s) at first contact, along −z
  /// Tangential velocity at first contact (m/s, world x and y) for oblique impacts; 0 = normal.
  Eigen::Vector2d v_tangential = Eigen::Vector2d::Zero();
  EffectOptions effects;
  IntegratorOptions integrator;
};

/// A broken rule of the impact options: `field` is spelt as the scene key that sets it
/// ("particle.material.E", "wall.nu", "impacts.v0", "effects.restitution", "integrator.dt",
/// "particle.mass_kg", "particle.inertia", "particle.spheres[3]"), so a scene can name its line.
struct OptionProblem {
  std::string field, rule;
};

/// The rules of each part of the options, checked once, at set-up, and worded once: the scene
/// parser tags these problems with key and line, the engine raises the first as an InputError.
std::vector<OptionProblem> check_materials(const Material& particle, const Material& wall);
std::vector<OptionProblem> check_effects(const EffectOptions& e);
/// Rules of the step and limit as given (an automatic step is checked against the limit by the engine).
std::vector<OptionProblem> check_integrator(const IntegratorOptions& in);
std::vector<OptionProblem> check_motion(double v0, const Eigen::Vector2d& v_tangential);
/// The mass, and the inertia tensor when a rotation model needs it.
std::vector<OptionProblem> check_mass(const MassProperties& m, bool needs_inertia);
std::vector<OptionProblem> check_spheres(const std::vector<Subsphere>& spheres);
/// All of the above.
std::vector<OptionProblem> check(const ImpactOptions& o);

/// What one impact gives (the columns of impacts.csv).
struct ImpactResult {
  int contacts_max = 0;       ///< most subspheres in contact at one step
  int contacts_distinct = 0;  ///< subspheres that touched at all
  int contact_phases = 0;     ///< separate intervals with at least one contact
  double f_max = 0;           ///< largest total normal force (N) at a step
  double t_contact = 0;       ///< first touch (t = 0) to final separation, s
  double t_in_contact = 0;    ///< time with at least one contact (excludes free flight between phases), s
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< rebound velocity (m/s, world)
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< rebound angular velocity (rad/s, world)
  double restitution = 0;                       ///< v_z / v0 after the impact
  double rotational_energy_fraction = 0;        ///< E_rot / E_kin after the impact
  /// (E_end − E_start − W_dissipative) / E_start: the integration error of the energy balance.
  double energy_error = 0;
  std::uint64_t steps = 0;
  bool complete = true;  ///< false if max_time was reached before the particle left for good
  /// The single-contact prediction for this orientation, made before the simulation
  /// (single_contact.hpp): the subsphere that touches first (its index in the particle), the
  /// elastic frictionless impact through it (N, s), and whether the first-order criterion
  /// expects a second subsphere to touch while it does.
  std::uint32_t first_subsphere = 0;
  double f_max_single = 0, t_contact_single = 0;
  bool multi_contact_predicted = false;
};

class ImpactEngine {
 public:
  /// Scratch memory for run(); one per thread.
  struct Workspace {
    std::vector<double> gap;
    std::vector<Eigen::Vector3d> offset;
    std::vector<Eigen::Vector2d> ft;  // tangential force history per subsphere
    std::vector<double> kt;           // its stiffness at the previous step
    std::vector<std::uint32_t> candidates;
    std::vector<std::uint8_t> state;
  };

  /// Checks the options once (check(); the first problem as InputError("ImpactOptions", field,
  /// rule)) and precomputes per-subsphere stiffnesses, the step and the contact skin; picks the
  /// loop specialised for the effect set, so effects not asked for cost nothing per step.
  explicit ImpactEngine(const ImpactOptions& o);
  ~ImpactEngine();
  ImpactEngine(ImpactEngine&&) noexcept;

  /// Simulates one impact: the particle is turned by `world_from_body`, placed with its lowest
  /// point on the wall (the analytic first contact, t = 0), moving at (v_t, −v0) without spin.
  ImpactResult run(const Eigen::Quaterniond& world_from_body, Workspace& w) const;
  ImpactResult run(const Eigen::Quaterniond& world_from_body) const;

  double dt() const;        ///< the time step in use, s
  double max_time() const;  ///< the time limit of one impact, s
  struct Setup;

 private:
  std::unique_ptr<const Setup> s_;
};

/// One impact, one-off (builds the engine each call).
ImpactResult simulate_impact(const ImpactOptions& o, const Eigen::Quaterniond& world_from_body);

}  // namespace qsphere::dem
