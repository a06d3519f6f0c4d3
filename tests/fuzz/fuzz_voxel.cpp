// libFuzzer target: the voxel image readers (NRRD raw, gzip and ascii; MetaImage raw and zlib;
// npy), each format on every input, and the boundary mesh of what they accept. Any input either
// gives an image whose flags match its sizes and whose mesh's indices are in range, or is refused
// with an InputError; anything else (a crash, a hang, an allocation a forged size asked for,
// undefined behaviour, another exception) is a bug. Voxel units. Thread-safety: one input at a time.
#include <cstdint>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/shape/voxel_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const char* ext : {".nrrd", ".mha", ".npy"}) {
    qsphere::VoxelImage im;
    try {
      im = qsphere::parse_voxel_image(bytes, ext, "fuzz");
    } catch (const qsphere::InputError&) {
      continue;
    }
    const std::size_t n = im.size[0] * im.size[1] * im.size[2];
    if (n == 0 || im.solid.size() != n) __builtin_trap();
    for (std::uint8_t f : im.solid)
      if (f > 1) __builtin_trap();
    if (!im.spacing.allFinite() || !(im.spacing.array() > 0).all()) __builtin_trap();
    if (n > 100000) continue;  // the mesh of a large image: time, not a finding
    try {
      const qsphere::SolidMesh m = qsphere::voxel_solid_mesh(im, "fuzz");
      for (const auto& t : m.triangles)
        for (auto i : t)
          if (i >= m.vertices.size()) __builtin_trap();
      if (m.triangles.empty() || m.components == 0) __builtin_trap();
    } catch (const qsphere::InputError&) {
    }
  }
  return 0;
}
