// Mesh files of a TriangleMesh: OFF, OBJ, PLY, STL through CGAL (17 significant digits), VTK XML
// PolyData written here (zlib-compressed inline binary or ASCII). Particle frame and unit as
// given. Thread-safety: pure functions.
#include <CGAL/boost/graph/IO/OBJ.h>
#include <CGAL/boost/graph/IO/OFF.h>
#include <CGAL/boost/graph/IO/PLY.h>
#include <CGAL/boost/graph/IO/STL.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "geometry/base/error.hpp"
#include "geometry/mesh/cgal_mesh.hpp"
#include "geometry/mesh/mesh_file.hpp"
#include "geometry/mesh/vtk_binary.hpp"
#include "geometry/model/particle_io.hpp"

namespace qsphere {

namespace {

using cgal_mesh::Mesh;
using cgal_mesh::to_surface_mesh;

// VTK PolyData: inline binary arrays compressed with zlib (the size of the ASCII form's ~1/5 for
// a mesh: 17-digit decimals become 8-byte doubles, then compressed), or ASCII with `ascii`.
std::string vtp(const TriangleMesh& m, bool ascii) {
  std::vector<double> points;
  for (const auto& p : m.vertices) points.insert(points.end(), {p.x(), p.y(), p.z()});
  std::vector<std::int64_t> connectivity, offsets, sphere, shell, cavity;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) connectivity.push_back(m.triangles[i][k]);
    offsets.push_back(std::int64_t(3 * (i + 1)));
  }
  for (auto k : m.triangle_sphere) sphere.push_back(k == kNoSphere ? -1 : std::int64_t(k));
  const bool shells = m.triangle_shell.size() == m.triangles.size() && !m.triangles.empty();
  if (shells)
    for (auto c : m.triangle_shell) shell.push_back(c), cavity.push_back(m.shell_cavity[c] ? 1 : 0);
  std::ostringstream o;
  auto array = [&](const char* type, const char* name, int components, const auto& v) {
    o << "        <DataArray type=\"" << type << "\"" << (name[0] ? std::string(" Name=\"") + name + "\"" : std::string())
      << (components > 1 ? " NumberOfComponents=\"" + std::to_string(components) + "\"" : std::string()) << " format=\""
      << (ascii ? "ascii" : "binary") << "\">\n";
    if (ascii) {
      for (std::size_t i = 0; i < v.size(); i += std::size_t(components)) {
        o << "         ";
        for (int c = 0; c < components; ++c) {
          if constexpr (std::is_floating_point_v<typename std::decay_t<decltype(v)>::value_type>)
            o << " " << format_double(v[i + std::size_t(c)]);
          else
            o << " " << v[i + std::size_t(c)];
        }
        o << "\n";
      }
    } else {
      o << "          " << vtk_compressed_array(v) << "\n";
    }
    o << "        </DataArray>\n";
  };
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\""
    << (ascii ? "" : " header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\"") << ">\n"
    << "  <PolyData>\n    <Piece NumberOfPoints=\"" << m.vertices.size() << "\" NumberOfPolys=\"" << m.triangles.size()
    << "\">\n      <Points>\n";
  array("Float64", "", 3, points);
  o << "      </Points>\n      <Polys>\n";
  array("Int64", "connectivity", 1, connectivity);
  array("Int64", "offsets", 1, offsets);
  o << "      </Polys>\n      <CellData Scalars=\"subsphere\">\n";
  array("Int64", "subsphere", 1, sphere);
  if (shells) {
    // Meshes of the union: each triangle's shell, and 1 where that shell is a cavity's wall.
    array("Int64", "shell", 1, shell);
    array("Int64", "cavity", 1, cavity);
  }
  o << "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return o.str();
}

}  // namespace

std::string mesh_to_string(const TriangleMesh& m, const std::string& ext, bool ascii) {
  if (ext == "vtp") return vtp(m, ascii);
  Mesh sm;
  if (!to_surface_mesh(m, sm)) throw std::logic_error("mesh is not 2-manifold; cannot write " + ext);
  std::ostringstream o;
  const auto np = CGAL::parameters::stream_precision(17).use_binary_mode(false);
  bool ok = false;
  if (ext == "off") ok = CGAL::IO::write_OFF(o, sm, np);
  else if (ext == "obj") ok = CGAL::IO::write_OBJ(o, sm, np);
  else if (ext == "ply") ok = CGAL::IO::write_PLY(o, sm, np);
  else if (ext == "stl") ok = CGAL::IO::write_STL(o, sm, np);
  else throw InputError("mesh format", ext, "unknown (off, obj, ply, stl, vtp)");
  if (!ok) throw Error("CGAL could not write the " + ext + " mesh");
  return o.str();
}


std::string mesh_file_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty()) e.erase(0, 1);
  for (char& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (e != "off" && e != "obj" && e != "ply" && e != "stl" && e != "vtp")
    throw InputError(path, "", "unknown mesh extension (use .off, .obj, .ply, .stl or .vtp)");
  return e;
}

}  // namespace qsphere
