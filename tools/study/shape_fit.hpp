// The record of `qsphere fit`: a mesh file fitted with balls (optimize/solid_fit), as a particle
// in the mesh's frame and a qsphere-fit/1 record of the exact errors, with the error-against-N
// curve. Lengths in the mesh's unit. Thread-safety: pure functions (the fit runs on TBB).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "geometry/model/particle_io.hpp"
#include "geometry/shape/voxel_image.hpp"
#include "optimize/solid_fit.hpp"

namespace qsphere::optimize {

struct ShapeFitReport {
  ParticleFile particle;  ///< O at the solid's centroid; meta.file_origin places it in the mesh's frame
  nlohmann::json record;  ///< qsphere-fit/1
  std::string curve_csv;  ///< n,symmetric_difference,evaluations
  std::string curve_svg;  ///< the same as a figure (log scale, the target dashed)
  bool interrupted = false;
};

/// Reads the shape at `path`, a mesh (read_solid_mesh) or a voxel image (read_voxel_image, its
/// sides from the file or `voxel_size`: set_voxel_size; then voxel_solid_mesh), InputError naming
/// the file and the rule; fits it under `o` and reports: the union's volume, centroid and principal moments against the solid's
/// (exact both), the angle between their principal frames, |U △ M|, |U ∩ M|, |U \ M|, |M \ U|
/// relative to |M| with their bound.
ShapeFitReport fit_shape_file(const std::string& path, const SolidFitOptions& o,
                              const std::optional<Eigen::Vector3d>& voxel_size = std::nullopt);

/// The same for a voxel image already read (Python's boolean arrays: `source` "<volume>"), its
/// sides set; the record gains a `voxels` block (sizes, sides, origin, solid voxels, unit).
ShapeFitReport fit_voxel_image(const VoxelImage& image, const std::string& source, const SolidFitOptions& o);

/// The same for a mesh already made a solid (make_solid_mesh), `source` naming it in the record
/// and in messages (Python's arrays: "<arrays>").
ShapeFitReport fit_shape(const SolidMesh& mesh, const std::string& source, const SolidFitOptions& o);

}  // namespace qsphere::optimize
