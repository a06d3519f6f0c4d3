// Multi-sphere particles fitted to a real shape's solid: N balls whose union's symmetric
// difference with the solid, |U △ M| / |M|, is minimised exactly (union_solid_overlap), from
// inscribed balls chosen greedily and grown to the medial axis, refined one ball at a time by
// gradient descent on the exact gradient, then heuristic random optimisation;
// or one count after another until a target is reached (the error-against-N curve).
// Lengths in the mesh's unit and frame. Thread-safety: one fit per call, no global state.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"

namespace qsphere::optimize {

struct SolidFitOptions {
  std::size_t n = 0;             ///< sphere count; 0: grow from 1 until `target`
  double target = 0;             ///< stop at |U △ M| / |M| ≤ target (0: none; needed when n = 0)
  std::size_t max_n = 1000;      ///< largest count tried when growing
  std::uint64_t evals_per_n = 1000;  ///< refinement budget of each count (the same result on any machine)
  double seconds_per_n = 0;      ///< or a time budget of each count (0: none; the result then depends on the machine)
  std::uint64_t seed = 1;        ///< the refinement's generator
  std::size_t candidates = 4000; ///< interior grid points that seed the inscribed balls (8 to 10⁴)
  double surface_tolerance = 0;  ///< the record's surface fraction within this of ∂U (unit; 0: 1 % of the solid's equal-volume radius)
  const std::atomic<bool>* stop = nullptr;  ///< set from outside: stop after the current evaluation
  std::function<void(const struct SolidFitStep&)> on_count;  ///< after each count's refinement (progress)
};

/// One count of the curve: its exact error after refinement.
struct SolidFitStep {
  std::size_t n = 0;
  double symmetric_difference = 0;  ///< |U △ M| / |M|
  std::uint64_t evaluations = 0;
};

struct SolidFitResult {
  std::vector<Sphere> spheres;   ///< the mesh's frame and unit
  UnionSolidOverlap overlap;     ///< of `spheres` with the solid, exact
  std::vector<SolidFitStep> curve;
  std::string stop_reason;       ///< "n" (the count given), "target", "max_n", "interrupted" (the best fit so far)
};

/// Fits balls to the solid `m`. The start: `candidates` points of a grid inside M, each the
/// centre of the largest ball inside M there (its distance to the surface); balls are taken
/// greedily by how many still-uncovered candidates they cover (lazy greedy), each grown to a
/// maximal inscribed ball. Each count is then refined on the exact |U △ M| / |M| with one block
/// (x, y, z, r) per ball: block gradient descent (SolidOverlapState::gradient) for three quarters
/// of the budget or until every ball rests, then heuristic_random_optimize for the rest; growing fits each count afresh from the first n greedy balls (the curve is the
/// error of an n-ball fit at each n). InputError (named
/// "SolidFitOptions") for options that cannot run: n = 0 without a target, no budget.
SolidFitResult fit_solid(const SolidMesh& m, const SolidFitOptions& o);

}  // namespace qsphere::optimize
