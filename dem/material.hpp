// Elastic materials and the effective moduli of a contact between two of them. SI units (Pa,
// kg/m³). Thread-safety: value types and pure functions.
#pragma once

#include <cmath>

namespace qsphere::dem {

/// An isotropic elastic material. `rigid` bodies do not deform (their E and ν are ignored).
struct Material {
  double E = 0;        ///< Young's modulus, Pa
  double nu = 0;       ///< Poisson's ratio, in (−1, 0.5)
  double density = 0; ///< kg/m³ (used only for the particle's mass)
  bool rigid = false;
};

/// Effective contact modulus E* = 1 / ((1 − ν₁²)/E₁ + (1 − ν₂²)/E₂), Pa; a rigid side adds 0.
/// For two equal materials E* = E / (2(1 − ν²)) (the paper's 36.55 GPa for fused silica).
inline double effective_modulus(const Material& a, const Material& b) {
  auto compliance = [](const Material& m) { return m.rigid ? 0.0 : (1 - m.nu * m.nu) / m.E; };
  return 1.0 / (compliance(a) + compliance(b));
}

/// Effective shear modulus G* = 1 / (2(2 − ν₁)(1 + ν₁)/E₁ + 2(2 − ν₂)(1 + ν₂)/E₂), Pa (Mindlin;
/// the convention of LAMMPS `pair granular` tangential `mindlin`); a rigid side adds 0.
inline double effective_shear_modulus(const Material& a, const Material& b) {
  auto compliance = [](const Material& m) { return m.rigid ? 0.0 : 2 * (2 - m.nu) * (1 + m.nu) / m.E; };
  return 1.0 / (compliance(a) + compliance(b));
}

}  // namespace qsphere::dem
