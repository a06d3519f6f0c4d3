// Export of a particle's subspheres to the clump formats DEM codes load. Coordinates are scaled by
// `scale` (e.g. metres per particle unit); masses need a density (kg/m³ with metres). Text only,
// 17 significant digits. Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/model/particle.hpp"

#include <Eigen/Core>

namespace qsphere {

enum class ClumpFormat { Xyzr, Liggghts, Yade, LammpsMolecule, DemeCsv, Vtp };

/// Parses "xyzr", "liggghts", "yade", "lammps", "deme", "vtp"; throws InputError.
ClumpFormat parse_clump_format(const std::string& name);

struct ExportOptions {
  ClumpFormat format = ClumpFormat::Xyzr;
  double scale = 1.0;    ///< output length per particle length unit
  double density = 1.0;  ///< mass per output length³ (1: per unit density, as `props`)
  /// Where the particle's O lies in the frame to write (particle units): the file frame of a clump
  /// read from another tool (file_origin); added to every coordinate of the frame-keeping formats.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// The main file's name as the snippets refer to it (the path's last component).
  std::string file_name = "clump";
  /// Also write the ready command or script for the code (liggghts, yade, lammps, deme).
  bool snippets = true;
  /// Whose mass properties `props` are, as the files' comments say it ("the exact solid's"; a
  /// fitted particle's "the fitted shape's own").
  std::string mass_source = "the exact solid's";
};

/// Whether `f` carries mass and inertia, in the file or in its snippet (all but xyzr and vtp):
/// export_clump then needs the exact solid's mass properties.
bool export_needs_mass(ClumpFormat f);

/// One output file: `suffix` is appended to the requested path ("" for the main file).
struct ExportFile {
  std::string suffix, content;
};

/// Renders the clump. `props` are the exact unit-density mass properties in particle units about
/// O (mass_properties; needed when export_needs_mass). LAMMPS molecule and DEM-Engine files are in
/// the principal frame about the centroid (LAMMPS: mass, com = 0 and the diagonal inertia in the
/// header; DEM-Engine: mass and principal moments in "<path>.props.txt", as it expects); xyzr,
/// liggghts, yade and vtp keep the particle frame moved by `origin`. Scaled by `scale` and
/// `density`. With `snippets`: LIGGGHTS "<path>.in" (fix particletemplate/multisphere with mass
/// and inertia_tensor), Yade "<path>.py" (the clump with its mass and principal moments), LAMMPS
/// "<path>.in" (molecule, create_atoms, fix rigid/small), DEM-Engine "<path>.cpp" (LoadClumpType).
std::vector<ExportFile> export_clump(const Particle& p, const MassProperties& props, const ExportOptions& o);

}  // namespace qsphere
