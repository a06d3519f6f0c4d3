// Values hashed by a 3D point into a uniform grid of cubic cells, for "what lies near this point"
// queries: the balls that can contain a point (BallGrid), the mesh points already placed near a
// new one. Particle frame and unit. Thread-safety: immutable after construction; queries are
// reentrant.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <unordered_map>
#include <utility>
#include <vector>

namespace qsphere {

/// A uniform grid of cells of side `cell` holding values of type T at points. Queries visit the
/// 27 cells around a point, in a fixed order (x, then y, then z offsets; insertion order within a
/// cell), so a value inserted within `cell` of the point is always visited.
template <class T>
class GridHash {
 public:
  explicit GridHash(double cell) : cell_(cell) {}
  void insert(const Eigen::Vector3d& at, T value) { cells_[key(cell_of(at))].push_back(std::move(value)); }
  /// Calls f(value) for every value in the 27 cells around p.
  template <class F>
  void for_each_near(const Eigen::Vector3d& p, F f) const {
    any_near(p, [&](const T& v) {
      f(v);
      return false;
    });
  }
  /// Whether pred(value) holds for a value in the 27 cells around p; stops at the first.
  template <class Pred>
  bool any_near(const Eigen::Vector3d& p, Pred pred) const {
    const Eigen::Vector3i c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const T& v : it->second)
            if (pred(v)) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / cell_)), int(std::floor(p.y() / cell_)), int(std::floor(p.z() / cell_)));
  }
  // 21 bits per axis (cells ±2²⁰ from O), xor-packed: distinct cells of one particle never share a key.
  static long long key(const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x() + (1 << 20)) << 42) ^ (static_cast<long long>(c.y() + (1 << 20)) << 21) ^
           static_cast<long long>(c.z() + (1 << 20));
  }
  double cell_;
  std::unordered_map<long long, std::vector<T>> cells_;
};

}  // namespace qsphere
