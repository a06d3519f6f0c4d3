// libFuzzer target: the orientation CSV reader (qw,qx,qy,qz per line). Every quaternion it
// returns is finite and of unit length to rounding; any other input is refused with an InputError.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto q = qsphere::dem::parse_orientations(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.csv");
    if (q.empty()) __builtin_trap();
    // |q| = 1 to a few ulps: the reader scales by the largest component before normalising.
    for (const auto& r : q)
      if (!r.coeffs().allFinite() || std::abs(r.norm() - 1.0) > 1e-14) __builtin_trap();
  } catch (const qsphere::InputError&) {
  }
  return 0;
}
