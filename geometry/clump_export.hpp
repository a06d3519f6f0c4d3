// Export of a particle's subspheres to the clump formats DEM codes load. Coordinates are scaled by
// `scale` (e.g. metres per particle unit); masses need a density (kg/m³ with metres). Text only,
// 17 significant digits. Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "geometry/exact_statistics.hpp"
#include "geometry/particle.hpp"

namespace qsphere {

enum class ClumpFormat { Xyzr, Liggghts, Yade, LammpsMolecule, DemeCsv, Vtp };

/// Parses "xyzr", "liggghts", "yade", "lammps", "deme", "vtp"; throws InputError.
ClumpFormat parse_clump_format(const std::string& name);

struct ExportOptions {
  ClumpFormat format = ClumpFormat::Xyzr;
  double scale = 1.0;      ///< output length per particle length unit
  double density = 2200.0; ///< mass per output length³ (fused silica in kg/m³ by default)
};

/// One output file: `suffix` is appended to the requested path ("" for the main file).
struct ExportFile {
  std::string suffix, content;
};

/// Renders the clump. `props` are the exact unit-density mass properties in particle units
/// (mass_properties); the formats that carry mass write the subspheres in the principal frame
/// about the centroid (LAMMPS molecule: mass, com = 0 and the diagonal inertia in the header;
/// DEM-Engine: mass and principal moments in "<path>.props.txt", as it expects), scaled by
/// `scale` and `density`. The other formats keep the particle frame.
std::vector<ExportFile> export_clump(const Particle& p, const MassProperties& props, const ExportOptions& o);

}  // namespace qsphere
