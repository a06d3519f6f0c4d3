// Clump file writers. Units: particle length × scale. Thread-safety: pure functions.
#include "geometry/clump_export.hpp"

#include <sstream>
#include <stdexcept>

#include "geometry/error.hpp"
#include "geometry/particle_io.hpp"
#include "geometry/version.hpp"

namespace qsphere {

ClumpFormat parse_clump_format(const std::string& n) {
  if (n == "xyzr") return ClumpFormat::Xyzr;
  if (n == "liggghts") return ClumpFormat::Liggghts;
  if (n == "yade") return ClumpFormat::Yade;
  if (n == "lammps") return ClumpFormat::LammpsMolecule;
  if (n == "deme") return ClumpFormat::DemeCsv;
  if (n == "vtp") return ClumpFormat::Vtp;
  throw InputError("export format", n, "unknown (xyzr, liggghts, yade, lammps, deme, vtp)");
}

std::vector<ExportFile> export_clump(const Particle& p, const MassProperties& props, const ExportOptions& o) {
  require(o.scale > 0, "ExportOptions", "scale", "must be > 0");
  require(o.density > 0, "ExportOptions", "density", "must be > 0");
  const double L = o.scale, L3 = L * L * L, L5 = L3 * L * L;
  const double mass = props.volume * L3 * o.density;
  auto f = [](double v) { return format_double(v); };
  std::ostringstream s;
  std::vector<ExportFile> out;
  switch (o.format) {
    case ClumpFormat::Xyzr:
      s << "# qsphere " << kVersion << " clump: " << p.spheres.size() << " subspheres, columns x y z r, scale " << f(L) << "\n";
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << "\n";
      break;
    case ClumpFormat::Liggghts:  // "spheres file F": x y z r per sphere, no comments
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << "\n";
      break;
    case ClumpFormat::Yade:  // ymport.textClumps, format x_y_z_r_clumpId
      s << "#format x_y_z_r_clumpId\n";
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << " 0\n";
      break;
    case ClumpFormat::LammpsMolecule: {
      // Coordinates in the principal frame about the centroid, so com = 0 and the inertia tensor
      // is diagonal: LAMMPS versions differ in how they order the off-diagonal terms. Per-atom
      // masses share the body mass in proportion to r³; the header's mass, com and inertia (the
      // exact solid's) override them for rigid-body fixes.
      double sum_r3 = 0;
      for (const auto& sp : p.spheres) sum_r3 += sp.radius * sp.radius * sp.radius;
      const Eigen::Vector3d I = props.principal_moments * L5 * o.density;
      s << "# qsphere " << kVersion << " clump in its principal frame about the centroid, scale " << f(L)
        << ", density " << f(o.density) << "\n\n";
      s << p.spheres.size() << " atoms\n" << f(mass) << " mass\n0 0 0 com\n"
        << f(I.x()) << " " << f(I.y()) << " " << f(I.z()) << " 0 0 0 inertia\n";
      s << "\nCoords\n\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) {
        const Eigen::Vector3d q = props.axes.transpose() * (p.spheres[i].centre - props.centroid) * L;
        s << i + 1 << " " << f(q.x()) << " " << f(q.y()) << " " << f(q.z()) << "\n";
      }
      s << "\nTypes\n\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) s << i + 1 << " 1\n";
      s << "\nDiameters\n\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) s << i + 1 << " " << f(2 * p.spheres[i].radius * L) << "\n";
      s << "\nMasses\n\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) {
        const double r = p.spheres[i].radius;
        s << i + 1 << " " << f(mass * r * r * r / sum_r3) << "\n";
      }
      break;
    }
    case ClumpFormat::DemeCsv: {
      s << "x,y,z,r\n";
      for (const auto& sp : p.spheres) {
        const Eigen::Vector3d q = props.axes.transpose() * (sp.centre - props.centroid) * L;
        s << f(q.x()) << "," << f(q.y()) << "," << f(q.z()) << "," << f(sp.radius * L) << "\n";
      }
      const Eigen::Vector3d moi = props.principal_moments * L5 * o.density;
      std::ostringstream m;
      m << "# qsphere " << kVersion << ": mass and principal moments for DEMSolver::LoadClumpType(mass, MOI, csv)\n"
        << "mass " << f(mass) << "\nmoi " << f(moi.x()) << " " << f(moi.y()) << " " << f(moi.z()) << "\n";
      out.push_back({".props.txt", m.str()});
      break;
    }
    case ClumpFormat::Vtp: {
      s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n"
        << "    <Piece NumberOfPoints=\"" << p.spheres.size() << "\" NumberOfVerts=\"" << p.spheres.size() << "\">\n"
        << "      <PointData Scalars=\"radius\">\n        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
      for (const auto& sp : p.spheres) s << "          " << f(sp.radius * L) << "\n";
      s << "        </DataArray>\n      </PointData>\n      <Points>\n"
        << "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      for (const auto& sp : p.spheres)
        s << "          " << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << "\n";
      s << "        </DataArray>\n      </Points>\n      <Verts>\n"
        << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) s << "          " << i << "\n";
      s << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) s << "          " << i + 1 << "\n";
      s << "        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
      break;
    }
  }
  out.insert(out.begin(), ExportFile{"", s.str()});
  return out;
}

}  // namespace qsphere
