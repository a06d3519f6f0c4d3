// Directions per second of the exact ρ (Embree + double decision) and of the plain double brute
// force, for regular particles of N = 40 … 30000 subspheres on 1 and 2 threads. Subsphere radius
// 0.2·√(300/N) R and depth band radius/4 keep the coverage of the N = 300 reference.
// Run by hand: build/tests/bench/bench_radial_depth. Thread-safety: benchmark driver.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <vector>

#include "geometry/rays/radial_depth.hpp"
#include "geometry/model/regular_particle.hpp"

namespace {

qsphere::Particle make_particle(std::size_t n) {
  qsphere::RegularParticleOptions o;
  o.n = n;
  o.radius = std::min(0.2 * std::sqrt(300.0 / double(n)), 0.5);
  o.depth = o.radius / 4.0;
  o.seed = 1;
  return qsphere::generate_regular_particle(o).particle;
}

void BM_Exact(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(1));
  const qsphere::RayCaster caster(make_particle(n));
  const std::uint64_t rays = 1u << 21;
  const qsphere::DirectionSampler dirs{rays, qsphere::Measure::SolidAngle, false, 0};
  std::vector<double> rho(rays);
  for (auto _ : state) {
    caster.cast(dirs, 0, rho);
    benchmark::DoNotOptimize(rho.data());
  }
  state.SetItemsProcessed(state.iterations() * rays);
}

void BM_BruteForce(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(1));
  const qsphere::Particle p = make_particle(n);
  const std::uint64_t rays = n >= 3000 ? (1u << 14) : (1u << 18);
  const qsphere::DirectionSampler dirs{rays, qsphere::Measure::SolidAngle, false, 0};
  std::vector<double> rho(rays);
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays, 256), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const auto h = qsphere::radial_distance_brute_force(p, dirs(i));
        rho[i] = h ? h->rho : NAN;
      }
    });
    benchmark::DoNotOptimize(rho.data());
  }
  state.SetItemsProcessed(state.iterations() * rays);
}

void BM_SceneBuild(benchmark::State& state) {
  const qsphere::Particle p = make_particle(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    qsphere::RayCaster caster(p);
    benchmark::DoNotOptimize(&caster);
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {40, 300, 3000, 30000})
    for (int t : {1, 2}) b->Args({n, t});
}

}  // namespace

BENCHMARK(BM_Exact)->Apply(sizes)->ArgNames({"N", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BruteForce)->Apply(sizes)->ArgNames({"N", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SceneBuild)->Arg(300)->Arg(30000)->ArgNames({"N"})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
