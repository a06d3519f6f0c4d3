// Triangle mesh files: OFF, OBJ, PLY and STL (ASCII, as CGAL 5.5 writes them), VTK XML PolyData.
// Particle frame and length unit as given. Thread-safety: pure functions.
#pragma once

#include <string>

#include "geometry/mesh/surface_mesh.hpp"

namespace qsphere {

/// The mesh format of the file `path` by its extension, lower-cased ("off", "obj", "ply", "stl",
/// "vtp"); InputError naming the file for any other, before anything is computed.
std::string mesh_file_extension(const std::string& path);

/// File formats by extension: off, obj, ply (ASCII), stl (ASCII), the bytes of CGAL 5.5's writers
/// from CGAL's half-edge mesh (refused when not 2-manifold), coordinates with 17 significant digits; vtp (VTK XML PolyData) written here, its arrays zlib-compressed inline
/// binary (vtk_binary.hpp), or ASCII with `ascii`. Returns the file text. Throws InputError for
/// an unknown extension.
std::string mesh_to_string(const TriangleMesh& m, const std::string& extension, bool ascii = false);

}  // namespace qsphere
