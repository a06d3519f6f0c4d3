// Constraints along a circle, g(t) = A cos t + B sin t − C ≥ 0, and the sub-arcs where all of
// them hold: how every builder of a sphere-patch arrangement decides its arcs (the radial outer
// surface's creases and silhouettes, the owner regions of the support function). Parameter t of
// a Circle3, radians. Used inside geometry/ only. Thread-safety: pure functions.
#pragma once

#include <vector>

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

/// The maximal sub-arcs of the circle where every constraint holds (none when nothing holds).
/// A breakpoint between two kept pieces is no vertex (a constraint that touches without cutting).
std::vector<KeptArc> kept_arcs(const std::vector<TrigConstraint>& cons);

/// Whether kept_arcs(cons) is non-empty, decided with an early exit (one sin/cos per piece tested).
/// The first `lead` constraints are decided alone first: when they hold nowhere, nothing else is
/// computed. Constraints that reject most of the circle are best placed first.
bool any_kept(const std::vector<TrigConstraint>& cons, std::size_t lead = 0);

}  // namespace qsphere::arcs
