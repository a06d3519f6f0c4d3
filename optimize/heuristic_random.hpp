// Heuristic random optimisation (Li & Rhinehart, Comput. Chem. Eng. 22 (1998) 427–444) for
// problems whose trial moves change one block of variables, so the goal can be re-evaluated
// incrementally. Units: the problem's. Thread-safety: one optimisation per problem object; the
// optimiser itself has no global state (its GSL generator lives in the call).
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace qsphere::optimize {

/// A minimisation problem with box bounds whose trials replace the variables of one block.
class BlockProblem {
 public:
  virtual ~BlockProblem() = default;
  virtual std::size_t dimension() const = 0;
  virtual std::size_t blocks() const = 0;
  /// Indices of the variables in block b.
  virtual std::span<const std::size_t> block(std::size_t b) const = 0;
  virtual double lower(std::size_t i) const = 0;
  virtual double upper(std::size_t i) const = 0;
  /// The current point (all variables) and its goal.
  virtual std::vector<double> point() const = 0;
  virtual double value() const = 0;
  /// Goal with block b's variables set to `trial` (ordered as block(b)), or nullopt when a
  /// constraint is violated. Leaves the current point unchanged.
  virtual std::optional<double> propose(std::size_t b, std::span<const double> trial) = 0;
  /// Makes the last proposal the current point.
  virtual void accept() = 0;
  /// Replaces the whole current point (for resuming); returns false when it is infeasible.
  virtual bool set_point(std::span<const double> x) = 0;
  /// Called every HroOptions::refresh_evals evaluations with a running epoch number and the
  /// schedule's progress in [0, 1] (HroOptions): a sampled goal may draw new samples here (so the
  /// search cannot overfit one sample set), more of them as progress rises, and re-evaluate the
  /// current point. Default: nothing.
  virtual void refresh(std::uint64_t /*epoch*/, double /*progress*/) {}
  /// The optimiser will accept trials up to `slack` worse than the current point (threshold
  /// accepting): their constraints must be checked. A problem may skip expensive constraint
  /// checks for trials beyond it (they are rejected anyway). Default: nothing to skip.
  virtual void accept_worse_by(double /*slack*/) {}
};

/// f(x) with bounds as a BlockProblem: one block of all variables (the classical algorithm) or
/// one block per variable. Starts at x0.
class FunctionProblem final : public BlockProblem {
 public:
  using Function = std::function<double(std::span<const double>)>;
  FunctionProblem(Function f, std::vector<double> lo, std::vector<double> hi, std::vector<double> x0,
                  bool block_per_variable = false);
  std::size_t dimension() const override { return x_.size(); }
  std::size_t blocks() const override { return blocks_.size(); }
  std::span<const std::size_t> block(std::size_t b) const override { return blocks_[b]; }
  double lower(std::size_t i) const override { return lo_[i]; }
  double upper(std::size_t i) const override { return hi_[i]; }
  std::vector<double> point() const override { return x_; }
  double value() const override { return fx_; }
  std::optional<double> propose(std::size_t b, std::span<const double> trial) override;
  void accept() override;
  bool set_point(std::span<const double> x) override;

 private:
  Function f_;
  std::vector<double> lo_, hi_, x_, trial_x_;
  std::vector<std::vector<std::size_t>> blocks_;
  double fx_ = 0, trial_f_ = 0;
};

struct HroOptions {
  std::uint64_t seed = 1;
  std::uint64_t max_evals = 100000;
  double max_seconds = 0;        ///< 0: no time limit
  double target = -INFINITY;     ///< stop once the goal is ≤ target
  std::uint64_t stall_evals = 0; ///< stop after this many evaluations without improvement (0: off)
  double initial_step = 0.1;     ///< σ as a fraction of each variable's bound range
  double grow = 1.5;             ///< σ ×= grow after an accepted trial
  double shrink = 0.9036020036;  ///< σ ×= shrink after a rejected one: 1.5^(-1/4), 1/5 rule
  double min_step = 1e-9, max_step = 0.5;  ///< σ limits, fractions of the range
  /// 0: one step size per variable; p > 0: variables i and j share a step when i ≡ j (mod p),
  /// e.g. p = variables per block, so every trial adapts the step of its kind of variable.
  std::size_t shared_step_period = 0;
  std::uint64_t refresh_evals = 0;  ///< call problem.refresh every this many evaluations (0: never)
  /// Threshold accepting (Dueck & Scheuer 1990): a trial up to T worse than the current point is
  /// accepted, T = threshold·(1 − progress), so the search can leave the shallow basins a count-
  /// based goal is full of and ends greedy. Progress is the larger of evals/max_evals and
  /// seconds/max_seconds (0 without either budget). 0: accept only trials that are not worse.
  double threshold = 0;
  const std::atomic<bool>* stop = nullptr;  ///< set asynchronously (signal) to stop cleanly
  std::function<void(std::uint64_t evals, double goal)> progress;  ///< every 1024 evaluations
};

/// Resumable state: everything needed to continue bit for bit.
struct HroState {
  std::vector<double> x, sigma;
  double goal = 0;
  std::uint64_t evals = 0, accepted = 0, last_improvement = 0;
  double seconds = 0;
  double refresh_progress = 0;  ///< the progress passed to the last problem.refresh
  std::string rng_state;  ///< GSL generator state, hex
};

struct HroResult {
  HroState state;
  std::string stop_reason;  ///< "evaluations", "time", "target", "stall", "interrupted"
};

inline constexpr const char* kHroGenerator = "gsl_rng_mt19937";

/// Minimises from the problem's current point (or from `resume`). Each step picks a block
/// uniformly at random, draws a Gaussian trial x_i + σ_i·N(0, 1) for its variables, reflects it
/// into the bounds (repair), evaluates, and accepts it if the goal is not worse (ties are accepted
/// so the search crosses the plateaus of count-based goals), or not worse by more than the
/// threshold T (HroOptions::threshold) — otherwise, or when a constraint is violated, rejects it.
/// Step sizes adapt per variable: ×grow after a trial that is not worse, ×shrink otherwise (Li &
/// Rhinehart's heuristic of expanding after success and contracting after failure, with
/// Rechenberg's 1/5-success factors). Without a threshold the current point is always the best
/// seen; with one, T has fallen to 0 by the end of the budget, so the search ends greedy.
HroResult heuristic_random_optimize(BlockProblem& problem, const HroOptions& options,
                                    const HroState* resume = nullptr);

/// A start point for FunctionProblem: each variable Gaussian about its range's midpoint with
/// σ = range/6, clipped into the bounds, from the seeded generator.
std::vector<double> gaussian_start(std::span<const double> lo, std::span<const double> hi, std::uint64_t seed);

}  // namespace qsphere::optimize
