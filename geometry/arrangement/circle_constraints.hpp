// Constraints along a circle, g(t) = A cos t + B sin t − C ≥ 0, and the sub-arcs where all of
// them hold: how every builder of a sphere-patch arrangement decides its arcs (the radial outer
// surface's creases and silhouettes, the owner regions of the support function). Parameter t of
// a Circle3, radians. Used inside geometry/ only. Thread-safety: pure functions.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere::arcs {

/// g(t) = A cos t + B sin t − C; the constraint holds where g ≥ 0. `id` names what it comes from
/// (the builder's convention), reported at the ends of kept arcs.
struct TrigConstraint {
  double A, B, C;
  int id;
};

/// A kept sub-arc t ∈ [t0, t1] (t1 > t0) with the constraints that bound it at either end; a
/// whole circle is (0, 2π, kNoBreak, kNoBreak).
struct KeptArc {
  double t0, t1;
  int id0, id1;
};
inline constexpr int kNoBreak = -1000;

/// t brought into [0, 2π).
double wrap(double t);

/// The roots of A cos t + B sin t = C, the one trigonometric solve of every arrangement builder:
/// t = φ ± δ with R = √(A² + B²), φ = atan2(B, A), δ = acos(C / R). `cuts` is false where the left
/// side never crosses C (|C| ≥ R, R = 0 or NaN: no sign change; tangency has measure 0), and then
/// φ and δ are not computed (the optimiser's trials reject most constraints here). Inline: it is
/// on the optimiser's hot path.
struct TrigRoots {
  bool cuts = false;
  double R = 0, phi = 0, delta = 0;
};
inline TrigRoots trig_roots(double A, double B, double C) {
  TrigRoots r;
  r.R = std::hypot(A, B);
  if (!(r.R > 0.0) || std::abs(C) >= r.R) return r;
  r.cuts = true;
  r.phi = std::atan2(B, A);
  r.delta = std::acos(C / r.R);
  return r;
}

/// The t in the open interval (t0, t1), t1 − t0 ≤ 2π, where A cos t + B sin t = C, appended to
/// `out` (a circle arc's crossings of a plane: latitudes of a patch frame, levels of a support
/// depth).
void trig_crossings(double A, double B, double C, double t0, double t1, std::vector<double>& out);

/// The maximal sub-arcs of the circle where every constraint holds (none when nothing holds).
/// A breakpoint between two kept pieces is no vertex (a constraint that touches without cutting).
std::vector<KeptArc> kept_arcs(const std::vector<TrigConstraint>& cons);

/// Whether kept_arcs(cons) is non-empty, decided with an early exit (one sin/cos per piece tested).
/// The first `lead` constraints are decided alone first: when they hold nowhere, nothing else is
/// computed. Constraints that reject most of the circle are best placed first.
bool any_kept(const std::vector<TrigConstraint>& cons, std::size_t lead = 0);

/// Outside ball s along circle c: |q(t) − X|² − r² ≥ 0, named `id`.
TrigConstraint outside_ball(const Circle3& c, const Sphere& s, int id);

/// Whether g fails all round the circle by a margin rounding cannot cross (C exceeds √(A² + B²)
/// by 1e-12 relative): kept_arcs and any_kept of any set that holds g are then empty.
bool fails_everywhere(const TrigConstraint& g);

/// A conservative running intersection of constraints along one circle, for an early exit: after
/// add(g) for each g of a set, empty() implies that kept_arcs of that set is empty (each kept
/// interval is widened by 1e-6 rad, beyond the rounding of its ends, so nothing kept_arcs keeps is
/// ever lost). Cost O(intervals) per constraint; a few random constraints empty a buried crease.
class ArcClipper {
 public:
  void add(const TrigConstraint& g);
  bool empty() const { return pieces_.empty(); }

 private:
  void intersect(double lo, double hi);  // with [lo, hi], 0 ≤ lo < hi ≤ 2π
  std::vector<std::pair<double, double>> pieces_{{0.0, 6.283185307179586}}, next_;
};

/// Appends to `out` the outside_ball constraints of circle c for the balls `spheres[i]`, i in both
/// ascending lists `a` and `b` (the common neighbours of a crease's two subspheres). Returns false
/// as soon as one of them fails everywhere: the circle lies inside that ball, no part of it is
/// outside every ball, and `out` is incomplete. This early exit is what keeps heavily overlapping
/// particles (most creases buried) near O(pairs) rather than O(pairs × neighbours).
bool common_outside(const Circle3& c, const std::vector<Sphere>& spheres, std::span<const std::uint32_t> a,
                    std::span<const std::uint32_t> b, std::vector<TrigConstraint>& out);

}  // namespace qsphere::arcs
