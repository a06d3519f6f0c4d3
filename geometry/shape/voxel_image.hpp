// Binary voxel images other tools write (µCT segmentations): NRRD (.nrrd, .nhdr), MetaImage
// (.mha, .mhd) and numpy (.npy) readers, and the exact boundary of the voxel solid as a mesh.
// Lengths in the file's unit (its spacing), its frame. Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/shape/solid_mesh.hpp"

namespace qsphere {

/// A 3-D image whose voxels are solid or not. Voxel (i, j, k) is the box centred at
/// origin + (i hx, j hy, k hz) with sides (hx, hy, hz): the convention of NRRD's `space origin`
/// and MetaImage's `Offset` (the first voxel's centre); a .npy file has no origin, 0 then.
struct VoxelImage {
  std::array<std::size_t, 3> size{0, 0, 0};           ///< voxels along x, y, z
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();   ///< voxel sides (unit)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();    ///< the centre of voxel (0, 0, 0) (unit)
  bool spacing_read = false;   ///< whether the file states the spacing (else it is a given or 1)
  std::string unit;            ///< the length unit the file names (NRRD `space units`), else ""
  std::string format;          ///< "nrrd", "metaimage" or "npy"
  std::vector<std::uint8_t> solid;  ///< 1 where solid, x fastest: index i + nx (j + ny k)
};

/// The voxel formats by extension (lower case, with the dot): ".nrrd", ".nhdr", ".mha", ".mhd", ".npy".
bool is_voxel_extension(const std::string& extension);

/// Reads another file a header names (NRRD `data file`, MetaImage `ElementDataFile`), the name
/// as the header gives it; the caller resolves it (read_voxel_image: beside the header).
using DetachedReader = std::function<std::string(const std::string& name)>;

/// Parses `bytes` as the format of `extension` into solid flags: a voxel is solid where its value
/// is not 0 (any integer or floating type; NaN refused). Every size is checked against the bytes
/// before anything is allocated from it, and InputError(source, entry, rule) names the header
/// line or the voxel of the first problem. Refused: other than 3 dimensions (a 4-D image with
/// one sample per voxel is accepted), more than 2³⁰ voxels, data shorter or longer than the sizes
/// say, a rotated or sheared grid (space directions / TransformMatrix not diagonal), a spacing
/// that is not finite and positive, more than one channel, unknown header fields. NRRD: raw,
/// gzip and ascii encodings, `spacings` or diagonal `space directions`, `space origin`,
/// `space units`. MetaImage: BinaryData True, CompressedData (zlib), ElementSpacing, Offset
/// (Origin, Position), identity TransformMatrix, LOCAL or a detached ElementDataFile. npy:
/// versions 1 to 3, bool, integer and float dtypes of either byte order, C or Fortran order;
/// array index (i, j, k) is voxel (x, y, z). `detached` reads a data file the header names (none:
/// refused).
VoxelImage parse_voxel_image(std::string_view bytes, const std::string& extension, const std::string& source,
                             const DetachedReader& detached = {});

/// Reads the image at `path` (format from the extension, case-insensitive; a detached data file
/// beside it). InputError naming the file.
VoxelImage read_voxel_image(const std::string& path);

/// The boundary of the voxel solid, exactly: every face between a solid voxel and one that is
/// not (or the image's outside), coplanar neighbours merged into rectangles (greedily, row by
/// row), two triangles each, facing out. So the mesh is the solid's boundary as a closed oriented
/// surface but not a 2-manifold: it has T-junctions where rectangles meet, and an edge of four
/// faces where two voxels touch only along it (the overlap, mass properties and inside tests need
/// only the former). `components` counts the solid's pieces (voxels sharing a face, an edge or a
/// corner are one piece), `cavities` the enclosed empty pieces (face-connected, not reaching the
/// image's border): both in M. InputError(source, …) when no voxel is solid or the boundary has
/// more than 10⁷ faces.
SolidMesh voxel_solid_mesh(const VoxelImage& image, const std::string& source);

/// Sets the voxels' sides (unit, per axis) from `voxel_size`, which is needed where the file states
/// none (a .npy file, a header without spacing) and refused where it contradicts the file's
/// (beyond 1e-9 relative): InputError naming `source` or "--voxel-size".
void set_voxel_size(VoxelImage& image, const std::optional<Eigen::Vector3d>& voxel_size, const std::string& source);

}  // namespace qsphere
