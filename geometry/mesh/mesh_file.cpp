// Mesh files of a TriangleMesh: OFF, OBJ, PLY, STL (ASCII, 17 significant digits) and VTK XML
// PolyData (zlib-compressed inline binary or ASCII). Particle frame and unit as given.
// Thread-safety: pure functions.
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

using cgal_mesh::K;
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

// The four ASCII formats as CGAL 5.5's writers lay them out (CGAL::IO::write_OFF, _OBJ, _PLY,
// _STL with stream_precision(17), whose bytes these are, tests/geometry: MeshFile), written
// from the half-edge mesh in its own vertex, face and face-vertex order: the same traversal
// without instantiating CGAL's writers (their named parameters and generic printers: 4–5 s of
// every cold build; Surface_mesh.h still declares them).
std::string cgal_ascii(const Mesh& sm, const std::string& ext) {
  std::ostringstream o;
  o.precision(17);
  auto point = [&](const K::Point_3& p) { o << p.x() << ' ' << p.y() << ' ' << p.z(); };
  auto corners = [&](Mesh::Face_index f, std::size_t base, const char* lead, const char* sep) {
    for (auto v : sm.vertices_around_face(sm.halfedge(f))) o << lead << (std::size_t(v) + base) << sep;
  };
  const std::size_t nv = sm.number_of_vertices(), nf = sm.number_of_faces();
  if (ext == "off") {
    o << "OFF\n" << nv << ' ' << nf << " 0\n";
    for (auto v : sm.vertices()) o << '\n', point(sm.point(v));
    o << '\n';
    for (auto f : sm.faces()) o << sm.degree(f) << ' ', corners(f, 0, " ", ""), o << '\n';
    o << '\n';
  } else if (ext == "obj") {
    o << "# file written from a CGAL tool in Wavefront obj format\n# " << nv << " vertices\n# "
      << sm.number_of_halfedges() << " halfedges\n# " << nf << " facets\n\n\n# " << nv
      << " vertices\n# ------------------------------------------\n\n";
    for (auto v : sm.vertices()) o << "v ", point(sm.point(v)), o << '\n';
    o << "\n# " << nf << " facets\n# ------------------------------------------\n\n";
    for (auto f : sm.faces()) o << "f ", corners(f, 1, " ", ""), o << '\n';
    o << "\n# End of Wavefront obj format #\n";
  } else if (ext == "ply") {
    o << "ply\nformat ascii 1.0\ncomment Generated by the CGAL library\nelement vertex " << nv
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << nf
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (auto v : sm.vertices()) point(sm.point(v)), o << " \n";
    for (auto f : sm.faces()) o << sm.degree(f) << ' ', corners(f, 0, "", " "), o << '\n';
  } else if (ext == "stl") {
    // Facet normal: CGAL's (the unit orthogonal vector of p, q, r; (1, 0, 0) for a collinear
    // triple), with p, q, r = target(h), target(next(h)), source(h) of the face's half-edge h.
    const K k;
    o << "solid\n";
    for (auto f : sm.faces()) {
      const auto h = sm.halfedge(f);
      const K::Point_3 &p = sm.point(sm.target(h)), &q = sm.point(sm.target(sm.next(h))), &r = sm.point(sm.source(h));
      K::Vector_3 n(1, 0, 0);
      if (!k.collinear_3_object()(p, q, r)) {
        n = k.construct_orthogonal_vector_3_object()(p, q, r);
        n = k.construct_divided_vector_3_object()(n, CGAL::approximate_sqrt(k.compute_squared_length_3_object()(n)));
      }
      o << "facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\nouter loop\n";
      for (const auto* c : {&p, &q, &r}) o << "vertex ", point(*c), o << '\n';
      o << "endloop\nendfacet\n";
    }
    o << "endsolid\n";
  }
  return o.str();
}

// The formats of mesh_to_string: the four CGAL layouts, and VTK XML PolyData.
bool cgal_ascii_format(const std::string& e) { return e == "off" || e == "obj" || e == "ply" || e == "stl"; }

}  // namespace

std::string mesh_to_string(const TriangleMesh& m, const std::string& ext, bool ascii) {
  if (ext == "vtp") return vtp(m, ascii);
  if (!cgal_ascii_format(ext))
    throw InputError("mesh format", ext, "unknown (off, obj, ply, stl, vtp)");
  Mesh sm;
  if (!to_surface_mesh(m, sm)) throw std::logic_error("mesh is not 2-manifold; cannot write " + ext);
  return cgal_ascii(sm, ext);
}


std::string mesh_file_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty()) e.erase(0, 1);
  for (char& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (!cgal_ascii_format(e) && e != "vtp")
    throw InputError(path, "", "unknown mesh extension (use .off, .obj, .ply, .stl or .vtp)");
  return e;
}

}  // namespace qsphere
