// The exact overlap of a union of balls with a mesh solid (union_solid_overlap), the goal a fit
// will optimise: an ellipsoid of semi-axes 2, 1, 1 meshed from a subdivided icosahedron (level L:
// 20·4^L triangles) against N balls strung along its axis. Wall time, all cores.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"

namespace {

qsphere::SolidMesh ellipsoid(int level) {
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
  qsphere::PolygonSoup s;
  for (const auto& x : v) s.vertices.push_back(Eigen::Vector3d(2 * x.x(), x.y(), x.z()));
  for (const auto& tr : f) s.faces.push_back({tr[0], tr[1], tr[2]});
  return qsphere::make_solid_mesh(s, "ellipsoid");
}

// N balls on the axis, each 0.9 of the local half-width, slightly off the axis.
std::vector<qsphere::Sphere> string_of_balls(int n) {
  std::vector<qsphere::Sphere> b;
  for (int k = 0; k < n; ++k) {
    const double x = -1.5 + 3.0 * (k + 0.5) / n;
    b.push_back({{x, 0.05 * std::sin(k), 0.05 * std::cos(k)}, 0.9 * std::sqrt(std::max(0.05, 1 - x * x / 4))});
  }
  return b;
}

void BM_OverlapEllipsoid(benchmark::State& state) {
  const qsphere::SolidMesh m = ellipsoid(int(state.range(0)));
  const auto balls = string_of_balls(int(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(qsphere::union_solid_overlap(balls, m).symmetric_difference);
  state.counters["triangles"] = double(m.triangles.size());
}

}  // namespace

BENCHMARK(BM_OverlapEllipsoid)->ArgsProduct({{3, 4, 5}, {10, 40, 160}})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
