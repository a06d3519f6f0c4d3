// Meshes the tests and benchmarks build by hand: a subdivided icosahedron (a sphere's or, scaled,
// an ellipsoid's mesh) as polygons. Unitless. Thread-safety: pure functions.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "geometry/shape/solid_mesh.hpp"

namespace qsphere::test {

/// The icosahedron subdivided `level` times (20·4^level triangles) with its vertices on the unit
/// sphere (so a vertex at each of ±x, ±y, ±z from level 1), scaled by (ax, ay, az); outward.
inline PolygonSoup icosphere_soup(int level, double ax = 1, double ay = 1, double az = 1) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<std::array<std::uint32_t, 3>> f{{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                              {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                              {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto m = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      if (const auto it = mid.find(key); it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = std::uint32_t(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (const auto& tr : f) {
      const auto a = m(tr[0], tr[1]), b = m(tr[1], tr[2]), c = m(tr[2], tr[0]);
      g.push_back({tr[0], a, c});
      g.push_back({tr[1], b, a});
      g.push_back({tr[2], c, b});
      g.push_back({a, b, c});
    }
    f = g;
  }
  PolygonSoup s;
  for (const auto& x : v) s.vertices.push_back(Eigen::Vector3d(ax * x.x(), ay * x.y(), az * x.z()));
  for (const auto& tr : f) s.faces.push_back({tr[0], tr[1], tr[2]});
  return s;
}

}  // namespace qsphere::test
