// The patch arrangement and its boundary integrator on arrangements built by hand (no builder):
// caps, bands and a lune bounded by partial arcs that meet at vertices, each with its closed-form
// area, under integration poles in every relation to the patch (−pole inside, outside, the pole
// itself inside). Normalised units. Thread-safety: each test builds its own values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "geometry/arrangement/patch_arrangement.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"

using namespace qsphere;

namespace {
constexpr double kPi = std::numbers::pi;

// ∫ dA over the patches: G(θ) = r²(1 − cos θ) on the carrier of radius r, and the whole-carrier
// term when −pole lies in the patch is ∮ G(π) dφ = 4πr².
struct Area {
  static constexpr bool kSplitsArcs = false;
  struct Data {};
  std::size_t width() const { return 1; }
  Data prepare(const patch::Frame&, std::uint32_t) const { return {}; }
  void meridian(const Data&, const patch::Frame& F, const patch::ArcPoint& a, double* g) const {
    g[0] = F.r * F.r * (1 - std::cos(a.theta));
  }
  void cuts(const Data&, const patch::Frame&, const PatchArc&, std::vector<double>&) const {}
  void finish(const Data&, const patch::Frame& F, const Patch& p, double* sum, double*) const {
    if (p.antipole) sum[0] += 4 * kPi * F.r * F.r;
  }
};

// One carrier (centre c, radius r) as patch 0, the arcs given.
PatchArrangement one_patch(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& pole, std::vector<PatchArc> arcs) {
  PatchArrangement s;
  Patch p;
  p.centre = c;
  p.radius = r;
  p.pole = pole.normalized();
  p.state = arcs.empty() ? PatchState::Whole : PatchState::Bounded;
  for (std::uint32_t i = 0; i < arcs.size(); ++i) p.arcs.push_back(i);
  s.arcs = std::move(arcs);
  s.patches.push_back(p);
  return s;
}

// The whole circle of the carrier at height h (relative to its centre) along `axis`; patch 0 on
// the side the axis points to (left) or the other (right).
PatchArc latitude(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& axis, double h, bool patch_on_axis_side) {
  PatchArc a;
  a.circle = make_circle(c + h * axis, axis, std::sqrt(r * r - h * h));
  a.t0 = 0;
  a.t1 = 2 * kPi;
  if (patch_on_axis_side) a.left = 0;
  else a.right = 0;
  return a;
}

// The parameter of point q on circle C.
double param(const Circle3& C, const Eigen::Vector3d& q) {
  const Eigen::Vector3d w = q - C.centre;
  return std::atan2(w.dot(C.e2), w.dot(C.e1));
}

// The arc of C from point p to point q (both on C) that passes through m, walked in +t.
PatchArc partial(const Circle3& C, const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& m) {
  PatchArc a;
  a.circle = C;
  double t0 = param(C, p), t1 = param(C, q), tm = param(C, m);
  while (t1 <= t0) t1 += 2 * kPi;
  while (tm < t0) tm += 2 * kPi;
  if (tm > t1) {  // m lies on the other way round: walk q → p
    std::swap(t0, t1);
    while (t1 <= t0) t1 += 2 * kPi;
  }
  a.t0 = t0;
  a.t1 = t1;
  a.left = 0;
  return a;
}

// Area by the integrator after decide_antipoles with the exact membership test `inside`.
template <class Inside>
double area(PatchArrangement s, Inside inside, bool* antipole = nullptr) {
  decide_antipoles(s, [&](std::uint32_t, const Eigen::Vector3d& p) { return inside(p); });
  if (antipole) *antipole = s.patches[0].antipole;
  return patch::integrate_patches(s, Area{}, 1e-13).sum[0];
}

std::vector<Eigen::Vector3d> poles() {
  return {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.3, -0.5, 0.81),
          Eigen::Vector3d(-0.2, 0.9, -0.4)};
}

}  // namespace

// Tolerance for every area below: the integrator's budget is 1e-13 absolute and the arcs are
// exact circles, so the sums are good to rounding (a few ε times 4πr²); 1e-12 leaves margin.
constexpr double kTol = 1e-12;

TEST(PatchArrangement, AWholeCarrierIsItsSphereUnderAnyPole) {
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  const double r = 0.6;
  for (const auto& pole : poles()) {
    bool anti = false;
    EXPECT_NEAR(area(one_patch(c, r, pole, {}), [](const Eigen::Vector3d&) { return true; }, &anti), 4 * kPi * r * r, kTol);
    EXPECT_TRUE(anti) << "a whole carrier holds −pole";
  }
}

TEST(PatchArrangement, ACapOnEitherSideOfALatitudeHasItsZoneArea) {
  // The cap above height h has area 2πr(r − h), the one below 2πr(r + h) (Archimedes), whatever
  // the frame's pole; the antipole flag is whether −pole's carrier point lies in the cap.
  const Eigen::Vector3d c(0.05, 0.1, -0.15), z = Eigen::Vector3d::UnitZ();
  const double r = 0.5;
  for (double h : {-0.4, -0.1, 0.0, 0.25, 0.49}) {
    for (const auto& pole : poles()) {
      // A pole or antipole on the boundary needs the builder's wedge (not set here): skipped.
      if (std::abs(std::abs(r * pole.normalized().z()) - std::abs(h)) < 1e-9) continue;
      const Eigen::Vector3d south = c - r * pole.normalized();
      bool anti = false;
      const double above = area(one_patch(c, r, pole, {latitude(c, r, z, h, true)}),
                                [&](const Eigen::Vector3d& p) { return (p - c).z() > h; }, &anti);
      EXPECT_NEAR(above, 2 * kPi * r * (r - h), kTol) << "h " << h << " pole " << pole.transpose();
      EXPECT_EQ(anti, (south - c).z() > h) << "h " << h << " pole " << pole.transpose();
      const double below = area(one_patch(c, r, pole, {latitude(c, r, z, h, false)}),
                                [&](const Eigen::Vector3d& p) { return (p - c).z() < h; }, &anti);
      EXPECT_NEAR(below, 2 * kPi * r * (r + h), kTol) << "h " << h << " pole " << pole.transpose();
      EXPECT_EQ(anti, (south - c).z() < h) << "h " << h << " pole " << pole.transpose();
    }
  }
}

TEST(PatchArrangement, ABandBetweenTwoLatitudesOfATiltedAxis) {
  // Between heights h1 < h2 along a tilted axis: area 2πr(h2 − h1).
  const Eigen::Vector3d c(0, 0, 0), a = Eigen::Vector3d(1, 2, -2).normalized();
  const double r = 1.0, h1 = -0.3, h2 = 0.6;
  for (const auto& pole : poles()) {
    const double got = area(one_patch(c, r, pole, {latitude(c, r, a, h1, true), latitude(c, r, a, h2, false)}),
                            [&](const Eigen::Vector3d& p) { return p.dot(a) > h1 && p.dot(a) < h2; });
    EXPECT_NEAR(got, 2 * kPi * r * (h2 - h1), kTol) << "pole " << pole.transpose();
  }
}

TEST(PatchArrangement, ALuneOfPartialArcsMeetingAtVerticesHasItsDihedralArea) {
  // Two half great circles through the vertices ±z bound the lune between the half-planes at
  // azimuths 0 and α: area 2αr². Each arc keeps the lune on its left. The poles ±z are vertices
  // (a pole on the boundary needs the builder's wedge): the other poles are used.
  const double r = 0.8;
  const Eigen::Vector3d c(0.2, 0.1, -0.3), N = c + r * Eigen::Vector3d::UnitZ(), S = c - r * Eigen::Vector3d::UnitZ();
  for (double alpha : {0.4, kPi / 2, 2.5}) {
    const Eigen::Vector3d u0(1, 0, 0), ua(std::cos(alpha), std::sin(alpha), 0);
    // Plane of azimuth 0 with normal +y: the lune (azimuth in (0, α)) is on the +y side.
    const Circle3 C0 = make_circle(c, Eigen::Vector3d::UnitY(), r);
    // Plane of azimuth α with normal pointing back into the lune.
    const Eigen::Vector3d na(std::sin(alpha), -std::cos(alpha), 0);
    const Circle3 Ca = make_circle(c, na, r);
    std::vector<PatchArc> arcs{partial(C0, N, S, c + r * u0), partial(Ca, S, N, c + r * ua)};
    auto in_lune = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d w = p - c;
      const double phi = std::atan2(w.y(), w.x());
      return phi > 0 && phi < alpha && std::hypot(w.x(), w.y()) > 0;
    };
    for (const auto& pole : poles()) {
      if (std::abs(pole.normalized().z()) > 1 - 1e-12) continue;
      const double got = area(one_patch(c, r, pole, arcs), in_lune);
      EXPECT_NEAR(got, 2 * alpha * r * r, kTol) << "alpha " << alpha << " pole " << pole.transpose();
    }
  }
}

TEST(PatchArrangement, APatchAndItsComplementSumToTheWholeCarrier) {
  // The same circles walked the other way bound the complement: the two areas add to 4πr² to
  // rounding, for a boundary crossing the pole's meridians at several places.
  const Eigen::Vector3d c(0, 0, 0), a = Eigen::Vector3d(0.3, 0.4, 0.5).normalized();
  const double r = 1.0, h = 0.2;
  for (const auto& pole : poles()) {
    const double in = area(one_patch(c, r, pole, {latitude(c, r, a, h, true)}), [&](const Eigen::Vector3d& p) { return p.dot(a) > h; });
    const double out = area(one_patch(c, r, pole, {latitude(c, r, a, h, false)}), [&](const Eigen::Vector3d& p) { return p.dot(a) < h; });
    EXPECT_NEAR(in + out, 4 * kPi * r * r, kTol) << "pole " << pole.transpose();
  }
}
