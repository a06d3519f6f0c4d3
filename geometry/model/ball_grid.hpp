// Balls hashed by centre into a uniform grid, for "which balls can contain this point" queries.
// Particle frame and unit. Thread-safety: immutable after construction; queries are reentrant.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "geometry/model/particle.hpp"

namespace qsphere {

/// Cells of the largest diameter: every ball containing a point has its centre in one of the 27
/// cells around it, so for_each_near(p, f) calls f(k) for a superset of the balls containing p
/// (O(balls per cell); a clump with one huge ball puts all in few cells). Independent of the
/// arrangements' neighbour lists, for checks and estimators.
class BallGrid {
 public:
  explicit BallGrid(const std::vector<Sphere>& s) {
    for (const Sphere& b : s) cell_ = std::max(cell_, 2 * b.radius);
    for (std::uint32_t k = 0; k < s.size(); ++k) cells_[key(cell_of(s[k].centre))].push_back(k);
  }
  template <class F>
  void for_each_near(const Eigen::Vector3d& p, F f) const {
    const Eigen::Vector3i c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it != cells_.end())
            for (std::uint32_t k : it->second) f(k);
        }
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / cell_)), int(std::floor(p.y() / cell_)), int(std::floor(p.z() / cell_)));
  }
  static long long key(const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x() + (1 << 20)) << 42) ^ (static_cast<long long>(c.y() + (1 << 20)) << 21) ^
           static_cast<long long>(c.z() + (1 << 20));
  }
  double cell_ = 0;
  std::unordered_map<long long, std::vector<std::uint32_t>> cells_;
};

}  // namespace qsphere
