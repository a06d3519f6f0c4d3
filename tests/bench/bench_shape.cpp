// The exact overlap of a union of balls with a mesh solid (union_solid_overlap), the goal a fit
// will optimise: an ellipsoid of semi-axes 2, 1, 1 meshed from a subdivided icosahedron (level L:
// 20·4^L triangles) against N balls strung along its axis. Wall time, all cores.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "geometry/shape/solid_mesh.hpp"
#include "geometry/shape/union_solid_overlap.hpp"
#include "test_meshes.hpp"

namespace {

qsphere::SolidMesh ellipsoid(int level) {
  return qsphere::make_solid_mesh(qsphere::test::icosphere_soup(level, 2, 1, 1), "ellipsoid");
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

// The same through a SolidOverlapper made once (the solid's frame, grid and volume reused).
void BM_OverlapperEllipsoid(benchmark::State& state) {
  const qsphere::SolidMesh m = ellipsoid(int(state.range(0)));
  const qsphere::SolidOverlapper overlap(m);
  const auto balls = string_of_balls(int(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(overlap(balls).symmetric_difference);
  state.counters["triangles"] = double(m.triangles.size());
}

// One ball's move through SolidOverlapState (what the fit's refinement pays per evaluation): the
// middle ball nudged back and forth, each proposal the incremental update of its neighbourhood.
void BM_OneBallMoveEllipsoid(benchmark::State& state) {
  const qsphere::SolidMesh m = ellipsoid(int(state.range(0)));
  const qsphere::SolidOverlapper overlap(m);
  const auto balls = string_of_balls(int(state.range(1)));
  qsphere::SolidOverlapState st(overlap, balls);
  const std::size_t k = balls.size() / 2;
  int i = 0;
  for (auto _ : state) {
    qsphere::Sphere b = balls[k];
    b.centre.y() += 1e-3 * ((i++ % 2) ? 1 : -1);
    benchmark::DoNotOptimize(st.propose(k, b).symmetric_difference);
  }
  state.counters["triangles"] = double(m.triangles.size());
}

}  // namespace

BENCHMARK(BM_OneBallMoveEllipsoid)->ArgsProduct({{3, 4, 5}, {10, 40, 160}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OverlapEllipsoid)->ArgsProduct({{3, 4, 5}, {10, 40, 160}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OverlapperEllipsoid)->ArgsProduct({{3, 4, 5}, {10, 40, 160}})->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
