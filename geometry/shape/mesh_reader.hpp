// Readers of the triangle and polygon mesh files other tools write: STL (ASCII and binary), OBJ,
// OFF and PLY (ASCII, binary little- and big-endian). Lengths in the file's unit, its frame.
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>

#include "geometry/shape/solid_mesh.hpp"

namespace qsphere {

/// The mesh formats by extension (lower case, with the dot): ".stl", ".obj", ".off", ".ply".
bool is_mesh_extension(const std::string& extension);

/// Parses `text` as the format of `extension` into polygons, every count and index checked
/// against the text before anything is allocated from it; InputError(source, entry, rule) names
/// the line (text formats) or the element (binary) of the first problem. STL: binary when the
/// size is 84 + 50·count bytes for the count in bytes 80–83, else ASCII (`solid` … `endsolid`,
/// facets of three vertices); the facet normals are ignored (the vertex order decides). OBJ:
/// `v` (x y z, an optional w ≠ 0 divides them) and `f` (1-based or negative indices, `i/t/n`
/// forms); the statements that do not shape the surface (vt, vn, vp, g, o, s, mtllib, usemtl)
/// are skipped, the others (l, p, curves) refused. OFF: `OFF` or `COFF`/`NOFF`/`CNOFF` headers,
/// `#` comments, per-face colours ignored. PLY: elements `vertex` (properties x, y, z of any
/// scalar type, others skipped) and `face` (a list property `vertex_indices` or `vertex_index`),
/// other elements skipped.
PolygonSoup parse_polygon_soup(std::string_view text, const std::string& extension, const std::string& source);

/// Reads the file at `path`, the format from its extension (case-insensitive). InputError naming
/// the file when it cannot be read or has another extension.
PolygonSoup read_polygon_soup(const std::string& path);

}  // namespace qsphere
