// The JSON records of the depth statistics and mass properties: what `qsphere profile --json`,
// `profile --exact --json` and `props --json` print and the Python module returns as dicts, from
// one place. Depths /R; mass properties in the caller's units (lengths × scale, masses × density).
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>

#include "geometry/statistics/depth_profile.hpp"
#include "geometry/statistics/exact_statistics.hpp"

namespace qsphere {

/// qsphere-profile/1 of a sampled profile made with options `o`, without "particle" and
/// "wall_time_s" (the caller's). Non-finite values are null.
nlohmann::json profile_json(const DepthProfile& r, const ProfileOptions& o);

/// qsphere-exact-profile/1 of an exact profile made with tolerance `tol`, without "particle" and
/// "wall_time_s".
nlohmann::json exact_profile_json(const ExactProfile& e, double tol);

/// Volume, area, mass, centroid, inertia (3×3, about the centroid), principal moments and axes
/// (columns) of `m` with lengths × `scale` and masses × `density`.
nlohmann::json mass_properties_json(const MassProperties& m, double scale, double density);

/// qsphere-props/1: the solid (top level; `solid_from` says which: "outer surface", the radial
/// solid, or "union with cavities filled"), the union of the subspheres (`union`, cavities
/// empty), `cavity_volume`, `pieces` and each cavity (volume, area, centroid), and the enveloping
/// sphere, with lengths × `scale` and masses × `density`, without "particle".
nlohmann::json props_json(const ClumpProperties& c, const MassProperties& envelope, double scale, double density);

/// A props record of a clump read about its bounding-box centre O, put in the file's frame:
/// "file_origin" (O in the file's frame, output units) set to `origin` and every centroid
/// (solid, union, enveloping sphere, cavities) moved by it.
void props_in_file_frame(nlohmann::json& props, const Eigen::Vector3d& origin);

/// Adds `shape` to a props record (mass_properties_json of carried_shape_mass, with its
/// `source`) when the particle file's `meta` carries the fitted shape's own mass properties;
/// nothing otherwise. InputError naming `source` for values that are not a solid's.
void add_shape_mass(nlohmann::json& props, const nlohmann::json& meta, const std::string& source, double scale, double density);

}  // namespace qsphere
