// libFuzzer target: the impact scene reader (TOML) and the engine's set-up checks. Any input
// either gives a scene whose engine options pass or fail the engine's rules with an InputError,
// or is refused by the reader with an InputError; anything else is a bug.
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "dem/scene.hpp"
#include "geometry/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const qsphere::dem::Scene s = qsphere::dem::parse_scene(text, "fuzz.toml");
    // One subsphere of radius 0.9 R off O and, for mass = "solid", its unit-density properties.
    const std::vector<qsphere::dem::Subsphere> spheres{{Eigen::Vector3d(0.1, 0, 0), 0.9}};
    qsphere::dem::UnitSolid solid;
    solid.volume = 4.0 / 3.0 * std::numbers::pi * 0.729;
    solid.centroid = Eigen::Vector3d(0.1, 0, 0);
    solid.inertia = Eigen::Matrix3d::Identity() * (0.4 * solid.volume * 0.81);
    const qsphere::dem::ImpactOptions o = qsphere::dem::impact_options(s, spheres, &solid);
    (void)qsphere::dem::make_engine(s, o, "fuzz particle");
    if (s.orientation_file.empty()) (void)qsphere::dem::impact_orientations(s, 4, s.seed);
  } catch (const qsphere::InputError&) {
  }
  return 0;
}
