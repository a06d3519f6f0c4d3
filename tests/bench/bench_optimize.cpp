// The optimiser's costs: goal evaluations per second for N = 160 at 10^5 directions, incremental
// (the depth goal, and with the contact goal too) against a full recount with the exact caster; and heuristic random optimisation against GSL's
// simulated annealing (gsl_siman) on the same particle problem with the same evaluation budget
// (counters: goal reached, seconds). Run by hand: build/tests/bench/bench_optimize.
// Thread-safety: benchmark driver.
#include <benchmark/benchmark.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_siman.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "geometry/model/regular_particle.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_optimizer.hpp"
#include "optimize/shape_problem.hpp"
#include "dem/scene.hpp"
#include "geometry/model/particle_io.hpp"

using namespace qsphere;
using namespace qsphere::optimize;

namespace {

const ReferenceHistogram& reference() {
  static const ReferenceHistogram h = [] {
    ExactOptions eo;
    eo.bins = 20;
    const ExactProfile e = exact_profile(generate_regular_particle({}).particle, eo);
    return ReferenceHistogram{e.edges, e.solid_angle.p, 0.2, 300, 0.05};
  }();
  return h;
}

// Goal from scratch: the particle's exact ρ on the problem's directions, binned.
double full_goal(const ShapeProblem& p) { return p.goal_of(p.full_counts()); }

// Times small random moves of one subsphere each (proposed, never accepted).
void propose_small_moves(benchmark::State& state, ShapeProblem& p, std::size_t n) {
  gsl_rng* r = gsl_rng_alloc(gsl_rng_mt19937);
  std::vector<double> v(2);
  const std::vector<double> x = p.point();
  for (auto _ : state) {
    const std::size_t k = gsl_rng_uniform_int(r, n);
    v[0] = std::clamp(x[2 * k] * (1 + 0.02 * (gsl_rng_uniform(r) - 0.5)), p.r_min(), p.r_max());
    v[1] = std::clamp(x[2 * k + 1] + 0.002 * gsl_rng_uniform(r), 0.0, p.sink_max());
    benchmark::DoNotOptimize(p.propose(k, v));
  }
  gsl_rng_free(r);
  state.SetItemsProcessed(state.iterations());
}

void BM_GoalIncremental(benchmark::State& state) {
  ShapeOptions so;
  so.n = 160;
  so.rays = 100000;
  ShapeProblem p(reference(), so, 1);
  propose_small_moves(state, p, so.n);
}

// The same trials with the contact goal of the paper's scene (match = both, 10^5 contact
// directions): what aiming at the wall adds per evaluation.
void BM_GoalIncrementalWithContact(benchmark::State& state) {
  ShapeOptions so;
  so.n = 160;
  so.rays = 100000;
  static const Particle ref = normalised(generate_regular_particle({}).particle);
  static const auto match =
      contact_match(dem::load_scene(std::string(QSPHERE_DATA_DIR) + "/scenes/paper.toml"), ref, reference(), so, Match::both, 1);
  ShapeProblem p(reference(), so, 1, match.get());
  propose_small_moves(state, p, so.n);
}

void BM_GoalFullRecount(benchmark::State& state) {
  ShapeOptions so;
  so.n = 160;
  so.rays = 100000;
  ShapeProblem p(reference(), so, 1);
  for (auto _ : state) benchmark::DoNotOptimize(full_goal(p));
  state.SetItemsProcessed(state.iterations());
}

// The same problem for gsl_siman: a configuration is the variable vector; the energy is the full
// goal (infeasible configurations get a penalty of 10, far above any histogram error).
struct SimanContext {
  ShapeProblem* problem;
  std::uint64_t evals = 0;
};
SimanContext* g_ctx = nullptr;

double siman_energy(void* xp) {
  auto* x = static_cast<std::vector<double>*>(xp);
  ++g_ctx->evals;
  return g_ctx->problem->set_point(*x) ? g_ctx->problem->value() : 10.0;
}
void siman_step(const gsl_rng* r, void* xp, double step) {
  auto* x = static_cast<std::vector<double>*>(xp);
  ShapeProblem& p = *g_ctx->problem;
  const std::size_t k = gsl_rng_uniform_int(r, p.blocks());
  for (std::size_t i : p.block(k)) {
    const double range = p.upper(i) - p.lower(i);
    (*x)[i] = std::clamp((*x)[i] + step * range * (2 * gsl_rng_uniform(r) - 1), p.lower(i), p.upper(i));
  }
}
double siman_metric(void* a, void* b) {
  const auto &x = *static_cast<std::vector<double>*>(a), &y = *static_cast<std::vector<double>*>(b);
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) s += (x[i] - y[i]) * (x[i] - y[i]);
  return std::sqrt(s);
}
void siman_copy(void* src, void* dst) { *static_cast<std::vector<double>*>(dst) = *static_cast<std::vector<double>*>(src); }
void* siman_copy_construct(void* xp) { return new std::vector<double>(*static_cast<std::vector<double>*>(xp)); }
void siman_destroy(void* xp) { delete static_cast<std::vector<double>*>(xp); }

constexpr std::size_t kN = 80;
constexpr std::uint64_t kRays = 20000;

// The comparison problem: the same start for both optimisers.
ShapeProblem comparison_problem() {
  ShapeOptions so;
  so.n = kN;
  so.rays = kRays;
  return ShapeProblem(reference(), so, 1);
}

void BM_HroIncremental(benchmark::State& state) {
  const auto budget = static_cast<std::uint64_t>(state.range(0));
  double goal = 0;
  for (auto _ : state) {
    ShapeProblem p = comparison_problem();
    HroOptions o;
    o.max_evals = budget;
    goal = heuristic_random_optimize(p, o).state.goal;
  }
  state.counters["goal_percent"] = 100 * goal;
  state.counters["evals"] = double(budget);
}

void BM_Siman(benchmark::State& state) {
  const auto budget = static_cast<std::uint64_t>(state.range(0));
  double goal = 0;
  for (auto _ : state) {
    ShapeProblem p = comparison_problem();
    SimanContext ctx{&p};
    g_ctx = &ctx;
    std::vector<double> x = p.point();
    // Temperatures from 1e-2 down to 1e-5 (goal differences of single moves are ~1e-4..1e-3),
    // iterations per temperature set so the schedule spends the evaluation budget.
    const double t0 = 1e-2, tmin = 1e-5, mu = 1.01;
    const int temps = int(std::ceil(std::log(t0 / tmin) / std::log(mu)));
    gsl_siman_params_t params{1, int(std::max<std::uint64_t>(1, budget / temps)), 0.05, 1.0, t0, mu, tmin};
    gsl_rng* r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 1);
    gsl_siman_solve(r, &x, siman_energy, siman_step, siman_metric, nullptr, siman_copy, siman_copy_construct,
                    siman_destroy, 0, params);
    gsl_rng_free(r);
    goal = p.set_point(x) ? p.value() : 10.0;
    state.counters["evals"] = double(ctx.evals);
  }
  state.counters["goal_percent"] = 100 * goal;
}

}  // namespace

BENCHMARK(BM_GoalIncremental)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GoalIncrementalWithContact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GoalFullRecount)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HroIncremental)->Arg(2000)->Arg(8000)->Arg(32000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Siman)->Arg(2000)->Arg(8000)->Unit(benchmark::kSecond)->Iterations(1);

BENCHMARK_MAIN();
