// libFuzzer target: the direction lines of `qsphere rho` ('x y z', or 'phi psi' when the first
// byte is odd). Every direction returned is a finite unit vector to rounding; any other input is
// refused with an InputError.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "geometry/model/direction_lines.hpp"
#include "geometry/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool angles = data[0] & 1;
  try {
    const auto d = qsphere::parse_direction_lines(std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1),
                                                  "fuzz.txt", angles);
    // A unit vector to a few ulps: the parser divides by the largest component, then by the norm.
    for (const auto& u : d)
      if (!u.allFinite() || std::abs(u.norm() - 1.0) > 1e-14) __builtin_trap();
  } catch (const qsphere::InputError&) {
  }
  return 0;
}
