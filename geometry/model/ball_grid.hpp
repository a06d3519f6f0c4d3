// Balls hashed by centre into a uniform grid, for "which balls can contain this point" queries.
// Particle frame and unit. Thread-safety: immutable after construction; queries are reentrant.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "geometry/model/grid_hash.hpp"
#include "geometry/model/particle.hpp"

namespace qsphere {

/// Cells of the largest diameter: every ball containing a point has its centre in one of the 27
/// cells around it, so for_each_near(p, f) calls f(k) for a superset of the balls containing p
/// (O(balls per cell); a clump with one huge ball puts all in few cells). Independent of the
/// arrangements' neighbour lists, for checks and estimators.
class BallGrid {
 public:
  explicit BallGrid(const std::vector<Sphere>& s) : grid_(cell_for(s)) {
    for (std::uint32_t k = 0; k < s.size(); ++k) grid_.insert(s[k].centre, k);
  }
  template <class F>
  void for_each_near(const Eigen::Vector3d& p, F f) const {
    grid_.for_each_near(p, f);
  }

 private:
  static double cell_for(const std::vector<Sphere>& s) {
    double cell = 0;
    for (const Sphere& b : s) cell = std::max(cell, 2 * b.radius);
    return cell;
  }
  GridHash<std::uint32_t> grid_;
};

}  // namespace qsphere
