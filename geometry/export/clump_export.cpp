// Clump file writers. Units: particle length × scale. Thread-safety: pure functions.
#include "geometry/export/clump_export.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "geometry/base/error.hpp"
#include "geometry/model/particle_io.hpp"
#include "geometry/base/version.hpp"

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

bool export_needs_mass(ClumpFormat f) { return f != ClumpFormat::Xyzr && f != ClumpFormat::Vtp; }

std::vector<ExportFile> export_clump(const Particle& p_about_O, const MassProperties& props_about_O, const ExportOptions& o) {
  require(o.scale > 0, "ExportOptions", "scale", "must be > 0");
  require(o.density > 0, "ExportOptions", "density", "must be > 0");
  require(o.origin.allFinite(), "ExportOptions", "origin", "must be finite");
  // The frame to write: the particle moved by `origin` (the file's frame of a foreign clump).
  Particle p = p_about_O;
  for (auto& sp : p.spheres) sp.centre += o.origin;
  MassProperties props = props_about_O;
  props.centroid += o.origin;
  const double L = o.scale, L3 = L * L * L, L5 = L3 * L * L;
  const double mass = props.volume * L3 * o.density;
  const Eigen::Matrix3d I = props.inertia * L5 * o.density;  // about the centroid, particle axes
  const Eigen::Vector3d moi = props.principal_moments * L5 * o.density, com = props.centroid * L;
  auto f = [](double v) { return format_double(v); };
  std::ostringstream s, snippet;
  std::vector<ExportFile> out;
  const std::string units = "lengths x " + f(L) + ", density " + f(o.density) + " (SI when --scale is in m and --density in kg/m^3)";
  switch (o.format) {
    case ClumpFormat::Xyzr:
      s << "# qsphere " << kVersion << " clump: " << p.spheres.size() << " subspheres, columns x y z r, scale " << f(L) << "\n";
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << "\n";
      break;
    case ClumpFormat::Liggghts:  // "spheres file F": x y z r per sphere, no comments
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << "\n";
      snippet << "# qsphere " << kVersion << ": the clump " << o.file_name << " as a LIGGGHTS template, with " << o.mass_source << " mass\n"
              << "# and inertia tensor about its centroid (" << f(com.x()) << " " << f(com.y()) << " " << f(com.z())
              << " in the spheres file's frame; LIGGGHTS\n# finds its own centre by Monte Carlo); " << units << ".\n"
              << "fix clump_template all particletemplate/multisphere 15485863 atom_type 1 density constant " << f(o.density)
              << " nspheres " << p.spheres.size() << " ntry 1000000 spheres file " << o.file_name << " scale 1 type 1 mass "
              << f(mass) << " inertia_tensor " << f(I(0, 0)) << " " << f(I(0, 1)) << " " << f(I(0, 2)) << " " << f(I(1, 1)) << " "
              << f(I(1, 2)) << " " << f(I(2, 2)) << "\n"
              << "fix clump_distribution all particledistribution/discrete 32452843 1 clump_template 1.0\n";
      if (o.snippets) out.push_back({".in", snippet.str()});
      break;
    case ClumpFormat::Yade:  // ymport.textClumps, format x_y_z_r_clumpId
      s << "#format x_y_z_r_clumpId\n";
      for (const auto& sp : p.spheres)
        s << f(sp.centre.x() * L) << " " << f(sp.centre.y() * L) << " " << f(sp.centre.z() * L) << " " << f(sp.radius * L) << " 0\n";
      snippet << "# qsphere " << kVersion << ": the clump " << o.file_name << " in Yade, with " << o.mass_source << " mass and principal\n"
              << "# moments; " << units << ". Run in Yade (yade " << o.file_name << ".py) or exec() it from a script\n"
              << "# after setting the material; the members are those of " << o.file_name << ".\n"
              << "from yade import Vector3\n"
              << "members = [  # x, y, z, r\n";
      for (const auto& sp : p.spheres)
        snippet << "    (" << f(sp.centre.x() * L) << ", " << f(sp.centre.y() * L) << ", " << f(sp.centre.z() * L) << ", " << f(sp.radius * L)
                << "),\n";
      snippet << "]\n"
              << "clump_id, member_ids = O.bodies.appendClumped([sphere((x, y, z), r) for x, y, z, r in members])\n"
              << "clump = O.bodies[clump_id]\n"
              << "clump.state.mass = " << f(mass) << "\n"
              << "# Yade's clump frame is the principal frame of its own estimate: give each of its axes the\n"
              << "# exact moment of the same rank (ascending).\n"
              << "exact = sorted([" << f(moi.x()) << ", " << f(moi.y()) << ", " << f(moi.z()) << "])\n"
              << "rank = sorted(range(3), key=lambda i: clump.state.inertia[i])\n"
              << "moments = [0.0, 0.0, 0.0]\n"
              << "for k, i in enumerate(rank):\n"
              << "    moments[i] = exact[k]\n"
              << "clump.state.inertia = Vector3(*moments)\n";
      if (o.snippets) out.push_back({".py", snippet.str()});
      break;
    case ClumpFormat::LammpsMolecule: {
      // Coordinates in the principal frame about the centroid, so com = 0 and the inertia tensor
      // is diagonal: LAMMPS versions differ in how they order the off-diagonal terms. Per-atom
      // masses share the body mass in proportion to r³; the header's mass, com and inertia (the
      // exact solid's) override them for rigid-body fixes.
      double sum_r3 = 0, reach = 0;
      for (const auto& sp : p.spheres) sum_r3 += sp.radius * sp.radius * sp.radius;
      s << "# qsphere " << kVersion << " clump in its principal frame about the centroid, scale " << f(L)
        << ", density " << f(o.density) << "\n\n";
      s << p.spheres.size() << " atoms\n" << f(mass) << " mass\n0 0 0 com\n"
        << f(moi.x()) << " " << f(moi.y()) << " " << f(moi.z()) << " 0 0 0 inertia\n";
      s << "\nCoords\n\n";
      for (std::size_t i = 0; i < p.spheres.size(); ++i) {
        const Eigen::Vector3d q = props.axes.transpose() * (p.spheres[i].centre - props.centroid) * L;
        reach = std::max(reach, q.norm() + p.spheres[i].radius * L);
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
      // create_atoms puts the molecule's geometric centre (the mean of its coordinates) on the site,
      // so the exact centre of mass lands at minus that mean; the body file gives LAMMPS the exact
      // mass, centre and inertia (principal axes = box axes: no rotation), which it would otherwise
      // compute from the atoms as if they did not overlap.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& sp : p.spheres) mean += props.axes.transpose() * (sp.centre - props.centroid) * L;
      mean /= double(p.spheres.size());
      const double box = 4 * reach;
      std::ostringstream body;
      body << "# qsphere " << kVersion << ": " << (o.mass_source == "the exact solid's" ? std::string("the exact solid") : o.mass_source + " mass properties")
           << " of " << o.file_name << " for fix rigid/small infile (ID mass xcm ycm zcm\n"
           << "# ixx iyy izz ixy ixz iyz vxcm vycm vzcm lx ly lz ixcm iycm izcm), placed as " << o.file_name << ".in places it\n"
           << "1\n1 " << f(mass) << " " << f(-mean.x()) << " " << f(-mean.y()) << " " << f(-mean.z()) << " " << f(moi.x()) << " "
           << f(moi.y()) << " " << f(moi.z()) << " 0 0 0 0 0 0 0 0 0 0 0 0\n";
      snippet << "# qsphere " << kVersion << ": the clump " << o.file_name << " as one rigid body in LAMMPS, with " << o.mass_source << " mass,\n"
              << "# centre of mass and inertia (" << o.file_name << ".body; without it LAMMPS would sum the overlapping atoms).\n"
              << "# The molecule is in the principal frame about the centroid (at " << f(com.x()) << " " << f(com.y()) << " "
              << f(com.z()) << "\n# in the input's frame); " << units << ".\n"
              << "units si\natom_style sphere\natom_modify map array\ndimension 3\nboundary f f f\n"
              << "region box block " << f(-box) << " " << f(box) << " " << f(-box) << " " << f(box) << " " << f(-box) << " " << f(box) << "\n"
              << "create_box 1 box\n"
              << "comm_modify cutoff " << f(2.5 * reach) << "  # ghost atoms must reach across the body\n"
              << "fix prop all property/atom mol ghost yes\n"
              << "molecule clump " << o.file_name << "\n"
              << "create_atoms 0 single 0 0 0 mol clump 15485863 units box rotate 0 0 0 1\n"
              << "fix clump all rigid/small molecule infile " << o.file_name << ".body\n";
      if (o.snippets) out.push_back({".body", body.str()});
      if (o.snippets) out.push_back({".in", snippet.str()});
      break;
    }
    case ClumpFormat::DemeCsv: {
      s << "x,y,z,r\n";
      for (const auto& sp : p.spheres) {
        const Eigen::Vector3d q = props.axes.transpose() * (sp.centre - props.centroid) * L;
        s << f(q.x()) << "," << f(q.y()) << "," << f(q.z()) << "," << f(sp.radius * L) << "\n";
      }
      std::ostringstream m;
      m << "# qsphere " << kVersion << ": mass and principal moments for DEMSolver::LoadClumpType(mass, MOI, csv)\n"
        << "mass " << f(mass) << "\nmoi " << f(moi.x()) << " " << f(moi.y()) << " " << f(moi.z()) << "\n";
      out.push_back({".props.txt", m.str()});
      snippet << "// qsphere " << kVersion << ": the clump " << o.file_name << " in Chrono DEM-Engine, with " << o.mass_source << " mass and\n"
              << "// principal moments (the CSV is in the principal frame about the centroid, which is at " << f(com.x()) << " "
              << f(com.y()) << " " << f(com.z()) << "\n// in the input's frame); " << units << ".\n"
              << "auto clump_type = DEMSim.LoadClumpType(" << f(mass) << ", make_float3(" << f(moi.x()) << ", " << f(moi.y()) << ", "
              << f(moi.z()) << "), \"" << o.file_name << "\", material);\n";
      if (o.snippets) out.push_back({".cpp", snippet.str()});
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
