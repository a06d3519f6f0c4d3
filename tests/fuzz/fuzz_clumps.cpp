// libFuzzer target: the readers of other tools' clump files (clump_io), every format on every
// input. Any input either gives clumps that obey the particle rules (finite, r > 0, inside their
// enveloping sphere about their box centre) or is refused with an InputError; anything else (a
// crash, a hang, undefined behaviour, another exception) is a bug.
#include <cmath>
#include <cstdint>
#include <string>

#include "geometry/model/clump_io.hpp"
#include "geometry/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using qsphere::InputFormat;
  for (InputFormat f : {InputFormat::Xyzr, InputFormat::Csv, InputFormat::YadeClumps, InputFormat::Liggghts,
                        InputFormat::LammpsMolecule}) {
    std::vector<qsphere::ClumpRecord> r;
    try {
      r = qsphere::parse_clumps(text, "fuzz.txt", f);
    } catch (const qsphere::InputError&) {
      continue;
    }
    if (r.empty()) __builtin_trap();
    for (const auto& c : r) {
      const qsphere::Particle& p = c.file.particle;
      if (p.spheres.empty() || !(p.enveloping_radius > 0)) __builtin_trap();
      for (const auto& s : p.spheres)
        if (!s.centre.allFinite() || !(s.radius > 0) || s.centre.norm() + s.radius > p.enveloping_radius * (1 + 1e-12))
          __builtin_trap();
    }
  }
  return 0;
}
