// The smooth integrands of the exact statistics and the mass properties over a patch arrangement
// (area, solid angle, ∫z, volume, first and second moments), with their closed-form meridian
// integrals. Internal to geometry/statistics (exact_statistics.cpp, mass_properties.cpp).
// Normalised units (R = 1), the patch frame. Thread-safety: pure inline functions and values.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/base/error.hpp"

namespace qsphere::smooth_terms {

/// The integrators' error budget must be positive (ExactOptions.tol, the mass properties' tol).
inline void check_tol(double tol) { require(tol > 0, "ExactOptions", "tol", "must be > 0"); }

using patch::ArcPoint;
using patch::Frame;
using patch::kPi;

// The smooth integrands of n (unit density, R = 1), one slot each.
enum Slot : int {
  kArea, kSolidAngle, kZSolidAngle, kZArea, kVolume,
  kMx, kMy, kMz,                      // first moment
  kSxx, kSyy, kSzz, kSxy, kSxz, kSyz,  // second moment
  kSlots
};
using Smooth = std::array<double, kSlots>;

inline void smooth_integrand(const Frame& F, const Eigen::Vector3d& n, double scale, Smooth& acc) {
  const Eigen::Vector3d p = F.X + F.r * n;
  const double pl = p.norm(), pn = F.X.dot(n) + F.r, r2 = F.r * F.r;
  const double wo = r2 * pn / (pl * pl * pl), z = 1.0 - pl;
  acc[kArea] += scale * r2;
  acc[kSolidAngle] += scale * wo;
  acc[kZSolidAngle] += scale * z * wo;
  acc[kZArea] += scale * z * r2;
  acc[kVolume] += scale * r2 * pn / 3.0;
  const double c = scale * r2 * pn / 4.0, d = scale * r2 * pn / 5.0;
  acc[kMx] += c * p.x();
  acc[kMy] += c * p.y();
  acc[kMz] += c * p.z();
  acc[kSxx] += d * p.x() * p.x();
  acc[kSyy] += d * p.y() * p.y();
  acc[kSzz] += d * p.z() * p.z();
  acc[kSxy] += d * p.x() * p.y();
  acc[kSxz] += d * p.x() * p.z();
  acc[kSyz] += d * p.y() * p.z();
}

// The mass slots of G(θ, φ) in closed form. On the carrier, n = c P + s A (c = cos θ', s = sin θ',
// P the pole, A the azimuth's unit vector), p = X + r n and p·n = r + X_P c + X_A s, so area,
// volume and moments are polynomials of degree ≤ 3 in (c, s) and each monomial c^a s^b integrates
// to K(a, b + 1) = ∫₀^θ cos^a sin^(b+1): no quadrature, exact up to rounding (absolute, relative
// to r² |p|²: 1 − cos θ is taken as 2 sin²(θ/2)).
inline Smooth mass_meridian(const Frame& F, double theta, double cphi, double sphi) {
  const Eigen::Vector3d& P = F.pole;
  const Eigen::Vector3d A = cphi * F.b1 + sphi * F.b2, &X = F.X;
  const double r = F.r, r2 = r * r, XP = X.dot(P), XA = X.dot(A);
  const double C = std::cos(theta), S = std::sin(theta), h = std::sin(0.5 * theta), omc = 2 * h * h, C2 = C * C;
  const double K01 = omc, K11 = omc * (1 + C) / 2, K21 = omc * (1 + C + C2) / 3, K31 = omc * (1 + C + C2 + C2 * C) / 4;
  const double K02 = (theta - S * C) / 2, K12 = S * S * S / 3, K22 = theta / 8 - std::sin(4 * theta) / 32;
  const double K03 = K01 - K21, K13 = K11 - K31;
  const double K04 = 3 * theta / 8 - std::sin(2 * theta) / 4 + std::sin(4 * theta) / 32;
  Smooth g{};
  g[kArea] = r2 * K01;
  g[kVolume] = r2 / 3 * (r * K01 + XP * K11 + XA * K02);
  const Eigen::Vector3d M = r2 / 4 *
                            (r * X * K01 + (r2 * P + XP * X) * K11 + (r2 * A + XA * X) * K02 + r * XP * P * K21 +
                             r * (XP * A + XA * P) * K12 + r * XA * A * K03);
  g[kMx] = M.x(), g[kMy] = M.y(), g[kMz] = M.z();
  const Eigen::Matrix3d Q0 = X * X.transpose(), Q1 = r * (X * P.transpose() + P * X.transpose()),
                        Q2 = r * (X * A.transpose() + A * X.transpose()), Q11 = r2 * P * P.transpose(),
                        Q12 = r2 * (P * A.transpose() + A * P.transpose()), Q22 = r2 * A * A.transpose();
  const Eigen::Matrix3d Sm = r2 / 5 *
                             (r * Q0 * K01 + (r * Q1 + XP * Q0) * K11 + (r * Q2 + XA * Q0) * K02 +
                              (r * Q11 + XP * Q1) * K21 + (r * Q12 + XP * Q2 + XA * Q1) * K12 + (r * Q22 + XA * Q2) * K03 +
                              XP * Q11 * K31 + (XP * Q12 + XA * Q11) * K22 + (XP * Q22 + XA * Q12) * K13 + XA * Q22 * K04);
  g[kSxx] = Sm(0, 0), g[kSyy] = Sm(1, 1), g[kSzz] = Sm(2, 2), g[kSxy] = Sm(0, 1), g[kSxz] = Sm(0, 2), g[kSyz] = Sm(1, 2);
  return g;
}

// G(θ, φ) = ∫₀^θ f sinθ' dθ' along the meridian of azimuth (cφ, sφ).
inline Smooth smooth_meridian(const Frame& F, double theta, double cphi, double sphi, bool halved = false,
                       bool mass_only = false) {
  if (mass_only) return mass_meridian(F, theta, cphi, sphi);
  Smooth g{};
  const auto& L = patch::legendre10();
  thread_local std::vector<double> cuts, fine;
  patch::meridian_pieces(F, 0.0, theta, cuts);
  if (halved) {  // every piece split in two: the refinement behind the inner error estimate
    fine.clear();
    for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
      fine.push_back(cuts[q]);
      fine.push_back(0.5 * (cuts[q] + cuts[q + 1]));
    }
    fine.push_back(cuts.back());
    cuts.swap(fine);
  }
  const Eigen::Vector3d az = cphi * F.b1 + sphi * F.b2;
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
    const double a0 = cuts[q], h = cuts[q + 1] - cuts[q];
    for (std::size_t i = 0; i < L.x.size(); ++i) {
      const double th = a0 + h * 0.5 * (L.x[i] + 1.0);
      const Eigen::Vector3d n = std::cos(th) * F.pole + std::sin(th) * az;
      smooth_integrand(F, n, 0.5 * h * L.w[i] * std::sin(th), g);
    }
  }
  return g;
}

// Area, solid angle, ∫z under both, volume and the first and second moments (with mass_only:
// area, volume and moments in closed form, the depth slots 0: the solid-angle weight 1/|p|³
// peaks where a surface passes near O, which any clump's may, and would set the adaptive rules'
// depth for integrals mass properties never use).
struct SmoothIntegrand {
  static constexpr bool kSplitsArcs = false;
  bool mass_only = false;
  struct Data {};
  std::size_t width() const { return kSlots; }
  Data prepare(const Frame&, std::uint32_t) const { return {}; }
  void meridian(const Data&, const Frame& F, const ArcPoint& a, double* g) const {
    const Smooth v = smooth_meridian(F, a.theta, a.cphi, a.sphi, false, mass_only);
    std::copy(v.begin(), v.end(), g);
  }
  void cuts(const Data&, const Frame&, const PatchArc&, std::vector<double>&) const {}
  void finish(const Data&, const Frame& F, const Patch& patch, double* sum, double* err) const {
    const bool antipole = patch.antipole;
    // Inner (meridian) rule error: the full meridian θ ∈ [0, π] with every piece halved, times
    // 2π, bounds what the fixed rule can lose on any meridian of this patch.
    const Smooth g = smooth_meridian(F, kPi, 1.0, 0.0, false, mass_only),
                 gf = smooth_meridian(F, kPi, 1.0, 0.0, true, mass_only);
    for (int j = 0; j < kSlots; ++j) err[j] += 2 * kPi * std::abs(gf[j] - g[j]);
    if (antipole) {
      constexpr int m = 48;  // periodic trapezoid: spectrally accurate in φ
      for (int i = 0; i < m; ++i) {
        const double phi = 2 * kPi * i / m;
        const Smooth v = smooth_meridian(F, kPi, std::cos(phi), std::sin(phi), false, mass_only);
        for (int j = 0; j < kSlots; ++j) sum[j] += v[j] * 2 * kPi / m;
      }
    }
  }
};

}  // namespace qsphere::smooth_terms
