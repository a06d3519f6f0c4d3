// Fibonacci lattice and icosphere. Unit vectors. Thread-safety: pure functions.
#include "geometry/model/sphere_grid.hpp"

#include "geometry/base/error.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace qsphere {

Eigen::Vector3d fibonacci_node(std::size_t i, std::size_t n) {
  const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
  // frac(i/φ): the product i·(1/φ) keeps ~1e-16·i absolute accuracy, ample for i up to 1e9.
  constexpr double inv_phi = 0.6180339887498948482;
  const double t = static_cast<double>(i) * inv_phi;
  const double az = 2.0 * std::numbers::pi * (t - std::floor(t));
  const double s = std::sqrt(std::max(0.0, (1.0 - z) * (1.0 + z)));
  return {s * std::cos(az), s * std::sin(az), z};
}

std::vector<Eigen::Vector3d> fibonacci_nodes(std::size_t n) {
  std::vector<Eigen::Vector3d> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = fibonacci_node(i, n);
  return v;
}

SphereGrid icosphere(int level) {
  require(level >= 0 && level <= 10, "icosphere", "level", "must be in [0, 10]");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  SphereGrid g;
  const double raw[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                             {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                             {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& r : raw) g.nodes.push_back(Eigen::Vector3d(r[0], r[1], r[2]).normalized());
  g.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      g.nodes.push_back((g.nodes[a] + g.nodes[b]).normalized());
      const int id = static_cast<int>(g.nodes.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(g.triangles.size() * 4);
    for (const auto& f : g.triangles) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    g.triangles = std::move(next);
  }
  return g;
}

int icosphere_level_for(std::size_t n) {
  std::size_t count = 12;
  for (int l = 0; l <= 10; ++l, count = 10 * ((count - 2) / 10 * 4) + 2)
    if (count == n) return l;
  return -1;
}

}  // namespace qsphere
