// Impact throughput: the paper scene against a hand-written normal-only loop, the cost of each
// effect when enabled, scaling with the number of subspheres; and Tsuji's calibration. SI units;
// impacts/s on the benchmark's thread. Built by the tests, run by hand: build/tests/bench/bench_dem
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "dem/ensemble.hpp"
#include "dem/hertz.hpp"
#include "dem/impact.hpp"
#include "dem/viscoelastic.hpp"
#include "geometry/model/regular_particle.hpp"

namespace {

using namespace qsphere;
using namespace qsphere::dem;

constexpr double kR = 2.5e-3;

ImpactOptions paper_options(std::size_t n = 300) {
  RegularParticleOptions ro;
  ro.n = n;
  ro.radius = std::min(0.9, 0.2 * std::sqrt(300.0 / double(n)));  // same coverage as the reference
  ro.depth = std::min(0.05, 1 - ro.radius);
  const ParticleFile p = generate_regular_particle(ro);
  ImpactOptions o;
  for (const auto& s : p.particle.spheres) o.spheres.push_back({s.centre * kR, s.radius * kR});
  o.particle = {71e9, 0.17, 2200};
  o.wall = {71e9, 0.17, 0};
  o.mass.mass = 2200 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  o.mass.inertia = Eigen::Matrix3d::Identity() * 0.4 * o.mass.mass * kR * kR;
  o.integrator.dt = 1e-7;
  return o;
}

void run_impacts(benchmark::State& state, const ImpactOptions& o) {
  const ImpactEngine e(o);
  ImpactEngine::Workspace w;
  std::uint64_t i = 0, steps = 0;
  for (auto _ : state) {
    const ImpactResult r = e.run(ensemble_orientation(OrientationSampling::paper_angles, 1, i++), w);
    steps += r.steps;
    benchmark::DoNotOptimize(r.f_max);
  }
  state.counters["impacts/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps/impact"] = double(steps) / double(state.iterations());
}

void BM_PaperScene(benchmark::State& state) { run_impacts(state, paper_options()); }
BENCHMARK(BM_PaperScene);

// What a researcher would write by hand for this one scene: Hertz only, isotropic rotation, all
// subspheres within a fixed skin of the wall listed once, stop when none touches and v_z > 0.
// No statistics beyond f_max and t_contact, no candidate refresh, no exact re-contact test.
void BM_HandWrittenNormalOnly(benchmark::State& state) {
  const ImpactOptions o = paper_options();
  const std::size_t n = o.spheres.size();
  const double E = effective_modulus(o.particle, o.wall), m = o.mass.mass, I = o.mass.inertia(0, 0), dt = 1e-7;
  std::vector<double> K(n);
  for (std::size_t k = 0; k < n; ++k) K[k] = hertz_stiffness(E, o.spheres[k].radius);
  std::vector<std::size_t> cand;
  std::vector<Eigen::Vector3d> b;
  std::vector<double> rr, kk;
  std::uint64_t i = 0;
  for (auto _ : state) {
    const Eigen::Quaterniond q0 = ensemble_orientation(OrientationSampling::paper_angles, 1, i++);
    Eigen::Matrix3d Rm = q0.toRotationMatrix();
    double low = 1e9;
    for (std::size_t k = 0; k < n; ++k) low = std::min(low, (Rm * o.spheres[k].centre).z() - o.spheres[k].radius);
    b.clear();
    rr.clear();
    kk.clear();
    for (std::size_t k = 0; k < n; ++k)
      if ((Rm * o.spheres[k].centre).z() - o.spheres[k].radius - low < 3e-5) {
        b.push_back(o.spheres[k].centre);
        rr.push_back(o.spheres[k].radius);
        kk.push_back(K[k]);
      }
    Eigen::Quaterniond q = q0;
    Eigen::Vector3d x(0, 0, -low), v(0, 0, -1), L = Eigen::Vector3d::Zero(), F = Eigen::Vector3d::Zero(), T = F;
    double fmax = 0, t = 0, tc = 0;
    bool touched = false;
    for (int step = 0; step < 100000; ++step) {
      const Eigen::Vector3d vh = v + F / m * (dt / 2), Lh = L + T * (dt / 2), wh = Lh / I;
      x += vh * dt;
      const double a = wh.norm() * dt;
      if (a > 0) q = (Eigen::Quaterniond(Eigen::AngleAxisd(a, wh.normalized())) * q).normalized();
      Rm = q.toRotationMatrix();
      F.setZero();
      T.setZero();
      int count = 0;
      for (std::size_t j = 0; j < b.size(); ++j) {
        const Eigen::Vector3d off = Rm * b[j];
        const double d = -(x.z() + off.z() - rr[j]);
        if (d > 0) {
          const double f = kk[j] * d * std::sqrt(d);
          F.z() += f;
          T += off.cross(Eigen::Vector3d(0, 0, f));
          ++count;
        }
      }
      v = vh + F / m * (dt / 2);
      L = Lh + T * (dt / 2);
      t += dt;
      fmax = std::max(fmax, F.z());
      if (count) touched = true, tc = t;
      if (touched && !count && v.z() > 0) break;
    }
    benchmark::DoNotOptimize(fmax);
    benchmark::DoNotOptimize(tc);
  }
  state.counters["impacts/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HandWrittenNormalOnly);

// Each effect alone on top of the paper scene.
void BM_Effect(benchmark::State& state) {
  ImpactOptions o = paper_options();
  switch (state.range(0)) {
    case 0: state.SetLabel("paper (isotropic rotation)"); break;
    case 1: o.effects.rotation = Rotation::none; state.SetLabel("rotation none"); break;
    case 2: o.effects.rotation = Rotation::full; state.SetLabel("rotation full tensor"); break;
    case 3: o.effects.damping = Damping::viscoelastic; o.effects.restitution = 0.8; state.SetLabel("+ viscoelastic"); break;
    case 4: o.effects.tangential = Tangential::coulomb; o.effects.friction = 0.3; state.SetLabel("+ coulomb"); break;
    case 5: o.effects.gravity = true; state.SetLabel("+ gravity"); break;
    case 6:
      o.effects.damping = Damping::viscoelastic;
      o.effects.restitution = 0.8;
      o.effects.tangential = Tangential::coulomb;
      o.effects.friction = 0.3;
      o.effects.gravity = true;
      o.effects.rotation = Rotation::full;
      state.SetLabel("all effects");
      break;
  }
  run_impacts(state, o);
}
BENCHMARK(BM_Effect)->DenseRange(0, 6);

// Scaling with N at the reference's coverage (R_k = 0.2 R √(300/N)).
void BM_Subspheres(benchmark::State& state) { run_impacts(state, paper_options(std::size_t(state.range(0)))); }
BENCHMARK(BM_Subspheres)->Arg(40)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Arg(10000)->Arg(30000);

// The one-off cost of Tsuji's calibration (once per engine) across restitutions, down to
// where α is within 2e-5 of the sticking limit √5.
void BM_TsujiAlpha(benchmark::State& state) {
  constexpr double restitutions[] = {0.9, 0.5, 0.1, 1e-10, 1e-300};
  constexpr const char* labels[] = {"e = 0.9", "e = 0.5", "e = 0.1", "e = 1e-10", "e = 1e-300"};
  const double e = restitutions[state.range(0)];
  for (auto _ : state) benchmark::DoNotOptimize(tsuji_alpha(e));
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_TsujiAlpha)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
