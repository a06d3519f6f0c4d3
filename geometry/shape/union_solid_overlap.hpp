// The overlap of a union of balls U and a mesh solid M, exactly: |U ∩ M| by the divergence
// theorem over the boundary of U ∩ M, the part of ∂U inside M (sphere patches, integrated by the
// patch integrator) and the part of ∂M inside U (planar, triangle_union_area); then |U △ M|,
// |U \ M| and |M \ U| from the exact |U| and |M|. Lengths in the caller's unit (the mesh's and
// the balls' common frame). Thread-safety: pure functions (TBB inside the integrator).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/shape/solid_mesh.hpp"

namespace qsphere {

struct UnionSolidOverlap {
  double union_volume = 0, solid_volume = 0;  ///< |U|, |M| (unit³)
  double common = 0;                          ///< |U ∩ M|
  double union_only = 0, solid_only = 0;      ///< |U \ M|, |M \ U|
  double symmetric_difference = 0;            ///< |U △ M| = |U \ M| + |M \ U|
  /// Bound on the error of `common` (and so of the others, twice for the symmetric difference):
  /// the integrator's estimate within `tol`, the mesh volume's rounding bound, and rounding of
  /// the planar part (a few ε of each triangle's area times its plane's offset). Infinite when
  /// the arrangement fails its check (a sphere's boundary arcs not closing, a solid angle outside
  /// [0, 4π]): the values are then not to be trusted.
  double error = 0;
};

/// The overlap of the union of `balls` (any clump: pieces, cavities and all) with the solid `m`,
/// `tol` the integrator's error budget (absolute, unit³). Cost: the triangles near each crease
/// arc and each ball (a grid of the triangles' boxes), a ray-parity inside test per crease piece
/// (the exact winding number, O(triangles), where a ray grazes an edge), and one integrated arc
/// per circle where a sphere crosses a face.
UnionSolidOverlap union_solid_overlap(std::span<const Sphere> balls, const SolidMesh& m, double tol = 1e-10);

class SolidOverlapState;

/// The same for many unions against one solid (an optimiser's goal): the solid's frame,
/// triangles, their grid and its volume prepared once. Thread-safety: the calls are const and
/// may run concurrently (each brings its own scratch).
class SolidOverlapper {
 public:
  explicit SolidOverlapper(const SolidMesh& m);
  ~SolidOverlapper();
  SolidOverlapper(const SolidOverlapper&) = delete;
  SolidOverlapper& operator=(const SolidOverlapper&) = delete;
  UnionSolidOverlap operator()(std::span<const Sphere> balls, double tol = 1e-10) const;
  double solid_volume() const;  ///< |M|, unit³
  /// Whether p (unit, the mesh's frame) is inside the solid: ray parity on the triangles' grid,
  /// the exact winding number where the ray grazes an edge. Concurrent calls are safe.
  bool contains(const Eigen::Vector3d& p) const;
  /// The distance (unit) from p to the mesh's surface, searching the grid outwards from p,
  /// first within `guess` (unit; 0: none) when the caller knows about how far it is.
  /// Concurrent calls are safe.
  double distance_to_surface(const Eigen::Vector3d& p, double guess = 0) const;

 private:
  friend class SolidOverlapState;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The overlap of a union that changes one ball at a time (an optimiser's trial moves), kept as
/// per-sphere and per-triangle terms: a move of ball k recomputes only the spheres whose balls
/// meet ball k before or after it (from the union of them and the balls meeting them, all that
/// shapes their boundary) and the triangles near either position, then adds the terms in index
/// order. So a move costs what ball k's neighbourhood costs, not the whole union, and the value
/// equals a fresh evaluation of the same balls up to rounding (tested). `tol` is the integrator's
/// budget per boundary arc (unit³). Thread-safety: one state per thread; `solid` must outlive it.
class SolidOverlapState {
 public:
  SolidOverlapState(const SolidOverlapper& solid, std::span<const Sphere> balls, double tol = 1e-14);
  ~SolidOverlapState();
  SolidOverlapState(const SolidOverlapState&) = delete;
  SolidOverlapState& operator=(const SolidOverlapState&) = delete;
  const UnionSolidOverlap& current() const;
  std::vector<Sphere> balls() const;  ///< the current balls (unit, the mesh's frame)
  /// The overlap with ball k replaced by `b`; nothing changes until accept(). InputError for k
  /// out of range.
  UnionSolidOverlap propose(std::size_t k, const Sphere& b);
  /// Makes the last proposal current (InputError when there is none).
  void accept();
  /// The derivative of the current |U △ M| (unit³) with respect to ball k's centre (x, y, z) and
  /// radius (unit²): ∫ (n, 1) dA over its exposed surface outside M less that inside M. Exact
  /// where that surface crosses ∂M transversally (the one-sided derivatives differ at tangency).
  Eigen::Vector4d gradient(std::size_t k) const;

 private:
  struct Data;
  std::unique_ptr<Data> d_;
};

}  // namespace qsphere
