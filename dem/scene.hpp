// Impact scenes: a TOML file naming the particle, its scale and mass model, both materials, the
// impact set, the effects, the integrator and the outputs. SI units (lengths in the particle
// file are multiplied by `scale`, the enveloping radius R in m). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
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

/// Parses and checks a scene. Every error is an InputError naming the file, the key with its
/// line, and the rule: unknown keys, missing required keys, wrong types, values out of range,
/// and combinations that make no sense (e.g. a restitution without viscoelastic damping).
Scene parse_scene(std::string_view text, const std::string& source);
Scene load_scene(const std::string& path);

/// Reads orientations, one `qw,qx,qy,qz` per line (a first line starting `qw` and # comments
/// allowed);
/// each is normalised; a zero or non-finite quaternion is an InputError naming the line.
std::vector<Eigen::Quaterniond> read_orientations(const std::string& path);

}  // namespace qsphere::dem
