// libFuzzer target: the mesh readers (STL ASCII and binary, OBJ, OFF, PLY ASCII and binary), each
// format on every input. Any input either gives polygons whose indices are in range, whose
// coordinates are finite and whose faces are all named, or is refused with an InputError;
// anything else (a crash, a hang, an allocation a forged count asked for, undefined behaviour,
// another exception) is a bug. Lengths as the file gives them. Thread-safety: one input at a time.
#include <cmath>
#include <cstdint>
#include <string>

#include "geometry/base/error.hpp"
#include "geometry/shape/mesh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const char* ext : {".stl", ".obj", ".off", ".ply"}) {
    qsphere::PolygonSoup s;
    try {
      s = qsphere::parse_polygon_soup(text, ext, "fuzz");
    } catch (const qsphere::InputError&) {
      continue;
    }
    if (s.face_entry.size() != s.faces.size()) __builtin_trap();
    for (const auto& v : s.vertices)
      if (!v.allFinite()) __builtin_trap();
    for (const auto& f : s.faces)
      for (auto i : f)
        if (i >= s.vertices.size()) __builtin_trap();
  }
  return 0;
}
