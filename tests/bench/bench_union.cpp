// Exact mass properties of the union of balls (union_mass_properties) against the radial solid
// (mass_properties): the reference particle, and random clumps of N balls of mixed radii at a
// fixed packing (overlapping, with cavities and several pieces). Wall time, all cores.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/model/regular_particle.hpp"

namespace {

qsphere::Particle reference() { return qsphere::generate_regular_particle({}).particle; }

// N balls of radius 0.15–0.4 (× the cube root of 10/N, so the volume fraction stays the same)
// uniform in the cube [-0.8, 0.8]³.
qsphere::Particle random_clump(int n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-0.8, 0.8), Rr(0.15, 0.4);
  const double shrink = std::cbrt(10.0 / n);
  qsphere::Particle p;
  double R = 0;
  for (int i = 0; i < n; ++i) {
    p.spheres.push_back({Eigen::Vector3d(U(rng), U(rng), U(rng)), shrink * Rr(rng)});
    R = std::max(R, p.spheres.back().centre.norm() + p.spheres.back().radius);
  }
  p.enveloping_radius = R;
  return p;
}

void BM_UnionReference(benchmark::State& state) {
  const qsphere::Particle p = reference();
  for (auto _ : state) benchmark::DoNotOptimize(qsphere::union_mass_properties(p).volume);
}

void BM_SolidReference(benchmark::State& state) {
  const qsphere::Particle p = reference();
  for (auto _ : state) benchmark::DoNotOptimize(qsphere::mass_properties(p).volume);
}

void BM_UnionSurfaceOnly(benchmark::State& state) {
  const qsphere::Particle p = state.range(0) == 0 ? reference() : random_clump(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(qsphere::union_surface(p).arcs.size());
}

// range(1): the integration tolerance 10^-range(1) (R-normalised).
void BM_UnionRandom(benchmark::State& state) {
  const qsphere::Particle p = random_clump(int(state.range(0)));
  const double tol = std::pow(10.0, -double(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(qsphere::union_mass_properties(p, tol).volume);
}

}  // namespace

BENCHMARK(BM_UnionReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolidReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnionSurfaceOnly)->Arg(0)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnionRandom)->ArgsProduct({{10, 100, 1000, 10000}, {12, 10, 8}})->ArgNames({"N", "tol_exp"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
