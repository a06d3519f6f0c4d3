// Heuristic random optimisation on standard test functions, its determinism, bounds, constraints
// and resumption; the shape problem's incremental goal and constraints.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>

#include "geometry/base/counter_rng.hpp"
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/model/regular_particle.hpp"
#include "optimize/heuristic_random.hpp"
#include "optimize/shape_problem.hpp"

using namespace qsphere;
using namespace qsphere::optimize;

namespace {
FunctionProblem make(FunctionProblem::Function f, std::size_t n, double lo, double hi, std::uint64_t seed,
                     bool per_variable = false) {
  std::vector<double> l(n, lo), h(n, hi);
  return FunctionProblem(std::move(f), l, h, gaussian_start(l, h, seed), per_variable);
}
double sphere(std::span<const double> x) {
  double s = 0;
  for (double v : x) s += v * v;
  return s;
}
double rosenbrock(std::span<const double> x) {
  return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
}

ReferenceHistogram reference_histogram(int bins) {
  const Particle ref = generate_regular_particle({}).particle;
  ExactOptions eo;
  eo.bins = bins;
  const ExactProfile e = exact_profile(ref, eo);
  return {e.edges, e.solid_angle.p, 0.2, 300, 0.05};
}
}  // namespace

TEST(HeuristicRandom, SphereFunctionReachesTheOrigin) {
  FunctionProblem p = make(sphere, 5, -5, 5, 1);
  HroOptions o;
  o.max_evals = 20000;
  const HroResult r = heuristic_random_optimize(p, o);
  // Adaptive steps converge linearly on a convex quadratic: 20000 trials reach ~1e-20; 1e-10 is
  // far from where a broken adaptation (stuck steps) would stop (~1e-2).
  EXPECT_LT(r.state.goal, 1e-10);
  EXPECT_EQ(r.state.goal, p.value());
}

TEST(HeuristicRandom, RosenbrockReachesTheValleyMinimum) {
  FunctionProblem p = make(rosenbrock, 2, -2, 2, 3);
  HroOptions o;
  o.max_evals = 100000;
  o.seed = 3;
  const HroResult r = heuristic_random_optimize(p, o);
  // The curved valley needs many small accepted steps; 1e-3 in x means f ≲ 1e-6.
  EXPECT_NEAR(r.state.x[0], 1.0, 1e-3);
  EXPECT_NEAR(r.state.x[1], 1.0, 2e-3);
}

TEST(HeuristicRandom, NoisyQuadraticEndsWithinTheNoise) {
  // f = |x − 0.3|² + noise of σ = 1e-3, the noise a deterministic hash of x (reproducible).
  auto noisy = [](std::span<const double> x) {
    double s = 0;
    std::uint64_t h = 0;
    for (double v : x) {
      s += (v - 0.3) * (v - 0.3);
      h ^= std::bit_cast<std::uint64_t>(v) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    }
    const double u1 = counter_uniform(h, 1, 0) + 1e-300, u2 = counter_uniform(h, 2, 0);
    return s + 1e-3 * std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  };
  FunctionProblem p = make(noisy, 3, -1, 1, 5);
  HroOptions o;
  o.max_evals = 20000;
  const HroResult r = heuristic_random_optimize(p, o);
  // Where |x − 0.3|² is below the noise (~1e-3) the search can no longer tell: within ~0.05.
  for (double v : r.state.x) EXPECT_NEAR(v, 0.3, 0.06);
}

TEST(HeuristicRandom, SameSeedSameResultOtherSeedOther) {
  auto run = [](std::uint64_t seed) {
    FunctionProblem p = make(rosenbrock, 2, -2, 2, 1);
    HroOptions o;
    o.max_evals = 3000;
    o.seed = seed;
    return heuristic_random_optimize(p, o).state.x;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(HeuristicRandom, BoundsAreRepairedByReflection) {
  // The unconstrained minimum (3, 3) lies outside [−1, 1]²: the search must end on the corner.
  FunctionProblem p = make([](std::span<const double> x) { return std::pow(x[0] - 3, 2) + std::pow(x[1] - 3, 2); }, 2, -1, 1, 2);
  HroOptions o;
  o.max_evals = 5000;
  const HroResult r = heuristic_random_optimize(p, o);
  for (double v : r.state.x) {
    EXPECT_LE(v, 1.0);
    EXPECT_NEAR(v, 1.0, 1e-6);
  }
}

TEST(HeuristicRandom, InfeasibleTrialsAreRejected) {
  // Minimise −x0 − x1 subject to x0² + x1² ≤ 1 (NaN outside): optimum at (1/√2, 1/√2).
  auto f = [](std::span<const double> x) {
    return x[0] * x[0] + x[1] * x[1] > 1 ? NAN : -x[0] - x[1];
  };
  FunctionProblem p(f, {-1, -1}, {1, 1}, {0, 0});
  HroOptions o;
  o.max_evals = 20000;
  const HroResult r = heuristic_random_optimize(p, o);
  EXPECT_LE(r.state.x[0] * r.state.x[0] + r.state.x[1] * r.state.x[1], 1.0);
  // Rejection stalls along an active constraint (steps shrink as trials across it fail): the
  // search ends within a few per cent of the boundary optimum, never beyond it.
  EXPECT_GE(r.state.goal, -std::sqrt(2.0));
  EXPECT_NEAR(r.state.goal, -std::sqrt(2.0), 0.05);
}

TEST(HeuristicRandom, ResumedRunContinuesBitForBit) {
  HroOptions o;
  o.max_evals = 4000;
  FunctionProblem a = make(rosenbrock, 2, -2, 2, 4);
  const HroResult whole = heuristic_random_optimize(a, o);
  FunctionProblem b = make(rosenbrock, 2, -2, 2, 4);
  o.max_evals = 1500;
  const HroResult first = heuristic_random_optimize(b, o);
  o.max_evals = 4000;
  FunctionProblem c = make(rosenbrock, 2, -2, 2, 99);  // another start: resume must override it
  const HroResult rest = heuristic_random_optimize(c, o, &first.state);
  EXPECT_EQ(rest.state.x, whole.state.x);
  EXPECT_EQ(rest.state.evals, whole.state.evals);
  EXPECT_EQ(rest.state.rng_state, whole.state.rng_state);
}

namespace {
// f(x) = x on [0, 1], recording each trial, whether it was accepted, and the slack announced.
class RecordingProblem final : public BlockProblem {
 public:
  struct Trial {
    double current, trial, slack;
    bool accepted = false;
  };
  std::vector<Trial> trials;
  std::size_t dimension() const override { return 1; }
  std::size_t blocks() const override { return 1; }
  std::span<const std::size_t> block(std::size_t) const override { return index_; }
  double lower(std::size_t) const override { return 0; }
  double upper(std::size_t) const override { return 1; }
  std::vector<double> point() const override { return {x_}; }
  double value() const override { return x_; }
  std::optional<double> propose(std::size_t, std::span<const double> t) override {
    trials.push_back({x_, t[0], slack_});
    return t[0];
  }
  void accept() override {
    trials.back().accepted = true;
    x_ = trials.back().trial;
  }
  bool set_point(std::span<const double> x) override { return (x_ = x[0]), true; }
  void accept_worse_by(double s) override { slack_ = s; }

 private:
  double x_ = 0.5, slack_ = -1;
  std::array<std::size_t, 1> index_{0};
};
}  // namespace

TEST(HeuristicRandom, ThresholdAcceptsTrialsWithinTheFallingSlackOnly) {
  RecordingProblem p;
  HroOptions o;
  o.max_evals = 2000;
  o.threshold = 0.2;
  heuristic_random_optimize(p, o);
  ASSERT_EQ(p.trials.size(), 2000u);
  std::size_t worse_accepted = 0;
  for (std::size_t e = 0; e < p.trials.size(); ++e) {
    const auto& t = p.trials[e];
    // The slack at evaluation e of an evaluation budget: T0·(1 − e/max_evals), told to the
    // problem before the trial (so it can check the constraints of every trial it may accept).
    const double slack = 0.2 * (1.0 - double(e) / 2000.0);
    EXPECT_DOUBLE_EQ(t.slack, slack) << e;
    EXPECT_EQ(t.accepted, t.trial <= t.current + slack) << e;
    worse_accepted += t.accepted && t.trial > t.current;
  }
  EXPECT_GT(worse_accepted, 50u) << "worse trials were accepted early on";
  EXPECT_LT(p.trials.back().slack, 1e-3) << "and the search ends greedy";
}

TEST(HeuristicRandom, ThresholdRunResumesBitForBit) {
  HroOptions o;
  o.max_evals = 4000;
  o.threshold = 0.05;
  FunctionProblem a = make(rosenbrock, 2, -2, 2, 4);
  const HroResult whole = heuristic_random_optimize(a, o);
  // The schedule follows the budget, so a run is cut (the stop flag, at the first progress
  // report) rather than given a smaller one; resumed under the same budget it continues exactly.
  std::atomic<bool> stop{false};
  HroOptions cut = o;
  cut.stop = &stop;
  cut.progress = [&](std::uint64_t, double) { stop = true; };
  FunctionProblem b = make(rosenbrock, 2, -2, 2, 4);
  const HroResult first = heuristic_random_optimize(b, cut);
  ASSERT_EQ(first.stop_reason, "interrupted");
  ASSERT_EQ(first.state.evals, 1024u);
  FunctionProblem c = make(rosenbrock, 2, -2, 2, 99);
  const HroResult rest = heuristic_random_optimize(c, o, &first.state);
  EXPECT_EQ(rest.state.x, whole.state.x);
  EXPECT_EQ(rest.state.goal, whole.state.goal);
  EXPECT_EQ(rest.state.rng_state, whole.state.rng_state);
}

TEST(ShapeProblem, IncrementalFeasibilityAgreesWithTheFullArrangement) {
  // Every trial is decided twice: incrementally (propose: the moved subsphere's own silhouette
  // and creases, the others' only where it uncovered them) and from scratch (set_point: the
  // whole exact arrangement of the trial particle). Wide sink bounds make holes, cliffs and
  // overhangs common; every trial may be accepted (infinite slack), so every one is checked.
  const ReferenceHistogram ref = reference_histogram(20);
  ShapeOptions so;
  so.n = 40;
  so.rays = 5000;
  so.r_min = 0.35;  // a loose dent rule (ρ ≥ 0.65): deep sinks fold creases and expose rims first
  so.r_max = 0.45;
  so.sink_max = 0.3;
  so.free_directions = true;  // sideways moves open cliffs and fold creases
  so.tangential_max = 0.4;
  ShapeProblem p(ref, so, 3), full(ref, so, 3);
  p.accept_worse_by(INFINITY);
  std::vector<double> x = p.point();
  std::size_t feasible = 0, infeasible = 0;
  for (std::uint64_t t = 0; t < 300; ++t) {
    const std::size_t k = std::size_t(counter_uniform(77, t, 0) * so.n);
    // Moves of a few per cent of the ranges, or of half of them.
    const double scale = counter_uniform(77, t, 5) < 0.5 ? 0.5 : 0.05;
    std::vector<double> v(4), y = x;
    for (std::size_t j = 0; j < 4; ++j) {
      const std::size_t i = 4 * k + j;
      const double lo = p.lower(i), hi = p.upper(i);
      // Sinks drift deeper (j = 1), so accepted moves accumulate towards the constraints.
      const double u = j == 1 ? counter_uniform(77, t, j + 1) : 2 * counter_uniform(77, t, j + 1) - 1;
      v[j] = std::clamp(x[i] + scale * (hi - lo) * u, lo, hi);
      y[i] = v[j];
    }
    const bool incremental = p.propose(k, v).has_value();
    const bool from_scratch = full.set_point(y);
    ASSERT_EQ(incremental, from_scratch) << "trial " << t << ", subsphere " << k;
    if (incremental) {
      p.accept();
      x = y;
      ++feasible;
    } else {
      ++infeasible;
    }
  }
  // Both kinds are frequent, so a check that always (or never) refuses would fail here.
  EXPECT_GT(feasible, 100u);
  EXPECT_GT(infeasible, 20u);
}

TEST(OuterSurface, ChecksLimitedToWhatAMovedBallUncoveredAgreeWithFullOnes) {
  // Random clusters of balls near the unit sphere, one ball moved: where a silhouette or crease
  // was free of exposure (or folds) before the move, the check limited to what the moved ball
  // uncovered (MovedBall) must agree with the full check after it. Radii and offsets are wide,
  // so exposed rims and folded creases are common on both sides.
  std::size_t cases = 0, exposed = 0, folded = 0;
  for (std::uint64_t t = 0; t < 3000; ++t) {
    auto u = [&](std::uint64_t i) { return counter_uniform(91, t, i); };
    std::vector<Sphere> balls;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(0) - 0.5, u(1) - 0.5, u(2) - 0.5).normalized();
    for (std::uint64_t b = 0; b < 8; ++b) {
      const Eigen::Vector3d d = (axis + 0.5 * Eigen::Vector3d(u(3 + 5 * b) - 0.5, u(4 + 5 * b) - 0.5, u(5 + 5 * b) - 0.5)).normalized();
      const double r = 0.1 + 0.25 * u(6 + 5 * b), depth = 0.3 * u(7 + 5 * b);
      balls.push_back({(1 - r - depth) * d, r});
    }
    const std::size_t k = std::size_t(u(60) * 8) % 8;
    const Sphere from = balls[k];
    Sphere to = from;
    to.centre += 0.15 * Eigen::Vector3d(u(61) - 0.5, u(62) - 0.5, u(63) - 0.5);
    to.radius = std::max(0.05, from.radius * (0.7 + 0.6 * u(64)));
    const MovedBall moved{from, to};
    std::vector<Sphere> after = balls;
    after[k] = to;
    auto others_of = [](const std::vector<Sphere>& all, std::size_t m, std::size_t n = SIZE_MAX) {
      std::vector<const Sphere*> o;
      for (std::size_t j = 0; j < all.size(); ++j)
        if (j != m && j != n) o.push_back(&all[j]);
      return o;
    };
    for (std::size_t m = 0; m < balls.size(); ++m) {
      if (m == k) continue;
      if (silhouette_exposed(balls[m], others_of(balls, m))) continue;  // exposed before: not our case
      const bool full = silhouette_exposed(after[m], others_of(after, m));
      EXPECT_EQ(silhouette_exposed(after[m], others_of(after, m), &moved), full) << t << " silhouette " << m;
      ++cases;
      exposed += full;
      for (std::size_t n = m + 1; n < balls.size(); ++n) {
        if (n == k || crease_folds(balls[m], balls[n], others_of(balls, m, n))) continue;
        const bool fold = crease_folds(after[m], after[n], others_of(after, m, n));
        EXPECT_EQ(crease_folds(after[m], after[n], others_of(after, m, n), &moved), fold) << t << " crease " << m << "," << n;
        ++cases;
        folded += fold;
      }
    }
  }
  // Enough cases where the move did expose or fold something, so a check that always says no fails.
  EXPECT_GT(exposed, 50u) << cases;
  EXPECT_GT(folded, 50u) << cases;
}

TEST(ShapeProblem, RaysFollowTheScheduleAndCountsStayExact) {
  const ReferenceHistogram ref = reference_histogram(20);
  const ShapeOptions so{.n = 80, .rays = 80000, .rays_start = 20000};
  ShapeProblem p(ref, so, 5);
  EXPECT_EQ(p.rays(), 20000u);
  EXPECT_EQ(p.rays_at(1.0), 80000u);
  EXPECT_EQ(p.rays_at(0.5), 40000u);  // geometric: 20000·4^½
  HroOptions o;
  o.max_evals = 3000;
  o.refresh_evals = 1000;
  o.threshold = 5e-4;
  const HroResult r = heuristic_random_optimize(p, o);
  // The last refresh, at 2000 of 3000 evaluations, drew rays_at(2/3) directions.
  EXPECT_EQ(r.state.refresh_progress, 2.0 / 3.0);
  EXPECT_EQ(p.rays(), p.rays_at(2.0 / 3.0));
  EXPECT_EQ(p.rays(), std::uint64_t(std::llround(20000 * std::pow(4.0, 2.0 / 3.0))));
  EXPECT_EQ(p.counts(), p.full_counts());
}

TEST(ShapeProblem, IncrementalCountsEqualFullRecountAfterThousandsOfMoves) {
  const ReferenceHistogram ref = reference_histogram(20);
  for (bool free : {false, true}) {
    ShapeOptions so;
    so.n = 80;
    so.rays = 30000;
    so.free_directions = free;
    ShapeProblem p(ref, so, 11);
    HroOptions o;
    o.max_evals = 4000;
    o.refresh_evals = 1500;  // crosses two redraws of the rays as well
    o.threshold = 1e-3;      // and accepts worse trials, whose constraints must then be checked
    const HroResult r = heuristic_random_optimize(p, o);
    ASSERT_GT(r.state.accepted, 300u) << "enough moves were applied";
    EXPECT_EQ(p.counts(), p.full_counts()) << (free ? "free directions" : "grid directions");
    EXPECT_EQ(p.goal_of(p.full_counts()), p.value());
    EXPECT_TRUE(ShapeProblem(p).set_point(p.point())) << "the point reached is feasible, checked from scratch";
  }
}

TEST(ShapeProblem, EveryConstraintRejectsAViolatingParticle) {
  const ReferenceHistogram ref = reference_histogram(20);
  const ShapeOptions so{.n = 40, .rays = 20000, .r_max = 0.6, .sink_max = 0.25};
  ShapeProblem p(ref, so, 1);
  const std::vector<double> x = p.point();
  ASSERT_TRUE(p.set_point(x));
  // Touching: the only subsphere at s = 0 may not sink.
  std::size_t touching = 0;
  for (std::size_t k = 0; k < so.n; ++k)
    if (x[2 * k + 1] == 0.0) touching = k;
  EXPECT_FALSE(p.propose(touching, std::vector<double>{x[2 * touching], 0.05}).has_value());
  // Holes and deep dents: every subsphere at the smallest radius and sunk deep leaves gaps
  // (trials are only checked when they could be accepted, so whole points are tested here).
  std::vector<double> small(x.size());
  for (std::size_t k = 0; k < so.n; ++k) {
    small[2 * k] = p.r_min();
    small[2 * k + 1] = k == 0 ? 0.0 : 0.25;
  }
  EXPECT_FALSE(p.set_point(small));
  // Inside the envelope is structural: s ≥ 0 by bounds, |X| + R = R − s.
  // Overhang: the regular particle N = 40, R_k = 0.4, depth 0.2 folds under itself.
  RegularParticleOptions ro;
  ro.n = 40;
  ro.radius = 0.4;
  ro.depth = 0.2;
  const Particle over = generate_regular_particle(ro).particle;
  std::vector<double> y(80);
  for (std::size_t k = 0; k < 40; ++k) {
    y[2 * k] = 0.4;
    y[2 * k + 1] = 1.0 - over.spheres[k].centre.norm() - 0.4;
  }
  y[1] = 0.0;  // touching
  EXPECT_FALSE(p.set_point(y));
  EXPECT_TRUE(p.set_point(x)) << "the feasible start is accepted again";
}
