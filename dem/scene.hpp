// Impact scenes: a TOML file naming the particle, its scale and mass model, both materials, the
// impact set, the effects, the integrator and the outputs. SI units (lengths in the particle
// file are multiplied by `scale`, the enveloping radius R in m). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dem/ensemble.hpp"
#include "dem/impact.hpp"

namespace qsphere::dem {

/// How the particle's mass and inertia are set.
enum class MassModel {
  enveloping_sphere,  ///< those of the solid sphere of radius R (the paper's choice), centre O
  solid,              ///< those of the union of subspheres (exact geometry), about its centroid
  given,              ///< mass, inertia and centre of mass from the scene
  shape,              ///< those the particle file carries for the real shape it was fitted to
                      ///< (meta.shape_mass, written by qsphere fit), about their centroid
};

struct Scene {
  std::string source;         ///< the file it came from
  std::string particle_file;  ///< resolved against the scene's directory; may be empty
  double scale = 0;           ///< R, m
  MassModel mass_model = MassModel::enveloping_sphere;
  double given_mass = 0;                                     ///< kg (given)
  Eigen::Matrix3d given_inertia = Eigen::Matrix3d::Zero();   ///< kg·m² about the centre of mass, body frame
  Eigen::Vector3d given_centre = Eigen::Vector3d::Zero();    ///< m, body frame (given)
  Material particle, wall;
  double v0 = 1;
  std::uint64_t count = 10000, seed = 1;
  OrientationSampling orientation = OrientationSampling::uniform;
  std::string orientation_file;  ///< a CSV of quaternions qw,qx,qy,qz instead of sampling
  EffectOptions effects;
  IntegratorOptions integrator;
  std::size_t histogram_bins = 40;
  /// The line of every key the file set ("effects.restitution" → 15), so that rules checked
  /// later (the engine's) can still name the line.
  std::map<std::string, std::size_t> key_lines;
  /// Values that are valid but outside the physical range of their unit (E = 72 Pa, R = 2.5 m,
  /// gravity pointing away from the wall), each "key (line N): what it is and what was probably
  /// meant". Commands print them; they never change the result.
  std::vector<std::string> warnings;
  /// Keys whose values a command-line flag replaced: key → flag ("effects.rotation" → "--rotation").
  std::map<std::string, std::string> overridden;
  /// Records that `flag` set `key`, so that messages about it name the flag, not the file's line.
  void override_by(const std::string& key, const std::string& flag);
  /// "key (line N)" when the file set `key`, "key (set by --flag)" when a flag did, else the key.
  std::string where(const std::string& key) const;
};

/// The scene's spelling of each choice, also used by summaries and command-line overrides.
const char* name(Damping d);
const char* name(Tangential t);
const char* name(Rotation r);
const char* name(MassModel m);
const char* name(OrientationSampling o);

/// The choice of type E (one of the enums above) spelled `text`, or nullopt.
template <class E>
std::optional<E> from_name(std::string_view text);

/// Replacements of a scene's choices (empty: keep the scene's), spelt as the scene spells them:
/// orientation "uniform" | "paper-angles", mass "enveloping-sphere" | "solid", rotation "none" |
/// "isotropic" | "full". `qsphere impact` takes them as flags, Python as keywords.
struct SceneOverrides {
  std::string orientation, mass, rotation;
};

/// Applies `o` to `s`, recording each replaced key as set by `prefix + name` ("--mass"). InputError
/// naming that flag for an unknown value, an orientation for a scene that reads its orientations
/// from a file, or a mass model for a scene that gives its own mass properties.
void apply_overrides(Scene& s, const SceneOverrides& o, const std::string& prefix = "--");

/// Parses and checks a scene. Every error is an InputError naming the file, the key with its
/// line, and the rule: unknown keys, missing required keys, wrong types, values out of range,
/// and combinations that make no sense (e.g. a restitution without viscoelastic damping).
Scene parse_scene(std::string_view text, const std::string& source);
Scene load_scene(const std::string& path);

/// The scene text `text` (named `source` in errors) with the key `key` ("effects.friction",
/// dotted as in the docs) set to `value`, a TOML value as text (0.3, "coulomb", [0, 0, -9.81],
/// true), the tables made as needed; an empty `value` removes the key. The result is TOML text to
/// parse_scene, which checks it by the scene's rules. InputError naming `key` for a value that is
/// not TOML or a path through a key that is not a table.
std::string scene_text_with(std::string_view text, const std::string& source, const std::string& key, const std::string& value);

/// The value of `key` in the scene text as TOML text, or "" when the text does not set it.
std::string scene_value(std::string_view text, const std::string& source, const std::string& key);

/// The keys the scene text sets, dotted, sorted.
std::vector<std::string> scene_keys(std::string_view text, const std::string& source);

/// The particle solid's mass properties per unit density in units of R, about O in the particle
/// frame (geometry's mass_properties of the normalised particle): what mass = "solid" needs; or
/// the fitted shape's that the particle file carries, for mass = "shape".
struct UnitSolid {
  double volume = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centroid
};

/// The engine options of scene `s` for a particle whose subspheres, in units of R in the particle
/// frame, are `spheres`: lengths × scale, the body frame at the centre of mass of the scene's
/// mass model (enveloping sphere: m = density·4/3 πR³, I = 2/5 mR² about O; solid: from `solid`,
/// which must then be given; given: the scene's values). Throws InputError naming the scene for a
/// solid mass model without `solid`.
ImpactOptions impact_options(const Scene& s, std::span<const Subsphere> spheres, const UnitSolid* solid = nullptr);

/// The engine for `o`, with any rule it breaks reported as an InputError naming the scene's
/// file and the key's line (check() of impact.hpp), or `particle_source` for the subspheres.
/// `guard_step`: a step that resolves the shortest contact in fewer steps than
/// TimeStepBounds::refuse_below is refused, naming integrator.dt and the contact time
/// (time_step.hpp); only `bench dem`, which sweeps the step on purpose, turns it off.
ImpactEngine make_engine(const Scene& s, const ImpactOptions& o, const std::string& particle_source = "particle",
                         bool guard_step = true);

/// The warning on the step of engine `e` built from `o` (below the warning bound of time_step.hpp,
/// or far above what accuracy needs), "integrator.dt (line N): sentence"; empty when there is none.
/// With Scene::warnings, what a command prints before the impacts.
std::string step_warning(const Scene& s, const ImpactOptions& o, const ImpactEngine& e);

/// The orientations of the ensemble: the scene's file (its first `count` if count > 0), or
/// `count` samples under `seed`.
std::vector<Eigen::Quaterniond> impact_orientations(const Scene& s, std::uint64_t count, std::uint64_t seed);

/// Orientations (body to world), one `qw,qx,qy,qz` per line (a first line starting `qw`, blank
/// lines and # comments allowed); each is normalised; a malformed line or a zero or non-finite
/// quaternion is an InputError naming `source` and the line.
std::vector<Eigen::Quaterniond> parse_orientations(std::string_view text, const std::string& source);

/// parse_orientations of the file at `path`.
std::vector<Eigen::Quaterniond> read_orientations(const std::string& path);

}  // namespace qsphere::dem
