// Ray-traced pictures of a particle (Embree): orthographic view, Lambert shading, subspheres
// coloured plainly, by radius or by depth z = R − |hit|. Lengths normalised by R; images are
// 8-bit RGB, row 0 at the top. Thread-safety: render_particle is reentrant (rows on TBB).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/union/particle_geometry.hpp"

namespace qsphere {

enum class RenderColour { plain, radius, depth };

struct RenderOptions {
  int size = 800;                                  ///< image width and height, pixels
  Eigen::Vector3d view{1.0, -1.3, 0.8};            ///< direction from O towards the viewer
  RenderColour colour = RenderColour::plain;
  int supersample = 2;                             ///< rays per pixel side (2: 4 rays per pixel)
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes
};

/// Renders the (normalised) particle seen from `o.view` with the whole enveloping sphere in the
/// frame, on g's Embree device. Throws InputError ("RenderOptions") for a size outside
/// [16, 8192], a zero view direction or a supersampling outside [1, 8].
Image render_particle(const ParticleGeometry& g, const RenderOptions& o = {});
/// One-off form.
Image render_particle(const Particle& p, const RenderOptions& o = {});

/// The image as PNG bytes (stb_image_write).
std::string png_bytes(const Image& image);

}  // namespace qsphere
