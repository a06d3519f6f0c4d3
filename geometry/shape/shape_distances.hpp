// How far a union of balls U and a mesh solid M stray from each other: the two one-sided
// Hausdorff distances, each bracketed by a branch and bound on the 1-Lipschitz distance, and the
// fraction of ∂M's area within a tolerance of ∂U, bracketed by subdividing its triangles. Lengths
// in the caller's unit (the mesh's and the balls' common frame). Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <span>

#include "geometry/model/particle.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"

namespace qsphere {

/// sup over the first set of the distance to the second, bracketed: lower ≤ sup ≤ upper, the lower
/// value attained at `at` (a point of the first set).
struct HausdorffBracket {
  double lower = 0, upper = 0;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  std::size_t cells = 0;  ///< branch-and-bound cells evaluated
};

/// The area of ∂M within `tolerance` of ∂U over ∂M's area, bracketed: fraction ≤ true ≤
/// fraction + undecided.
struct SurfaceWithin {
  double tolerance = 0, fraction = 0, undecided = 0;
  std::size_t pieces = 0;  ///< triangle pieces valued
};

struct ShapeDistances {
  HausdorffBracket union_to_solid;  ///< sup_{p ∈ U} d(p, M): how far the balls reach out of M
  HausdorffBracket solid_to_union;  ///< sup_{p ∈ M} d(p, U): how deep M's uncovered parts are
  SurfaceWithin surface;
};

struct ShapeDistanceOptions {
  double tol = 0;                  ///< upper − lower at which a bracket stops (unit; 0: 1e-3 of the solid's size) …
  double rel_tol = 1e-2;           ///< … or this fraction of its lower value, whichever is larger
  double surface_tolerance = 0;    ///< the tolerance of `surface` (unit; 0: 1e-2 of the solid's size)
  std::size_t max_cells = 50000;   ///< per Hausdorff bracket: the bracket is then as wide as it got
  int max_depth = 12;              ///< triangle subdivisions for `surface` at most (a piece smaller than 5 % of the tolerance is not split)
  std::size_t max_pieces = 150000;   ///< triangle pieces `surface` values at most (at least each triangle once)
};

/// The distances between the union of `balls` and the solid of `m` (its SolidOverlapper
/// `solid`, for inside tests and distances to ∂M). The solid's size: the radius of the ball of
/// its volume. The Hausdorff brackets: an octree over the first set's box, each cell's centre
/// valued exactly (d(p, U) = max(0, min_k |p − x_k| − r_k) from a grid of the balls; d(p, M) from
/// the triangles) and
/// bounded by that plus its half-diagonal (the distance is 1-Lipschitz), cells that miss the
/// first set or lie wholly in the second dropped, the cell of largest bound split first. The
/// surface fraction: a piece of ∂M is within τ of ∂U when a bound on its points' distance to ∂U
/// is at most τ, outside when a lower bound exceeds it, else split, the largest undecided pieces
/// first, until it is smaller than 5 % of τ or max_pieces are spent (what is left undecided is
/// bracketed). The bounds: on a piece wholly outside U, its exact least distance to the balls
/// and the least over the nearest balls of their largest corner distance (each convex); on a
/// piece that crosses ∂U, its longest edge; else its centre's bracket ± its radius (inside U:
/// the depth in the deepest ball, and the exit from U along three rays). InputError
/// ("ShapeDistanceOptions") for a negative option, a
/// max_cells under 9 or a max_depth over 16.
ShapeDistances shape_distances(std::span<const Sphere> balls, const SolidMesh& m, const SolidOverlapper& solid,
                               const ShapeDistanceOptions& o = {});

}  // namespace qsphere
