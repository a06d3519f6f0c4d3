// Heuristic random optimisation with per-variable adaptive Gaussian steps. Thread-safety: see
// header. Deterministic for a seed: every random number comes from one GSL mt19937 stream.
#include "optimize/heuristic_random.hpp"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>

#include "geometry/base/error.hpp"

namespace qsphere::optimize {

namespace {

struct RngDeleter {
  void operator()(gsl_rng* r) const { gsl_rng_free(r); }
};
using Rng = std::unique_ptr<gsl_rng, RngDeleter>;

Rng make_rng(std::uint64_t seed) {
  Rng r(gsl_rng_alloc(gsl_rng_mt19937));
  gsl_rng_set(r.get(), static_cast<unsigned long>(seed));
  return r;
}

std::string to_hex(const void* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s(2 * n, '0');
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) {
    s[2 * i] = d[b[i] >> 4];
    s[2 * i + 1] = d[b[i] & 15];
  }
  return s;
}

void from_hex(const std::string& s, void* p, std::size_t n) {
  if (s.size() != 2 * n) throw InputError("checkpoint", "state.rng_state", "generator state has the wrong size");
  auto* b = static_cast<unsigned char*>(p);
  auto v = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>(v(s[2 * i]) * 16 + v(s[2 * i + 1]));
}

// Reflect into [lo, hi] (repeatedly for large steps), then clamp against rounding.
double reflect(double v, double lo, double hi) {
  if (!(hi > lo)) return lo;
  const double w = hi - lo;
  double t = std::fmod(v - lo, 2 * w);
  if (t < 0) t += 2 * w;
  if (t > w) t = 2 * w - t;
  return std::clamp(lo + t, lo, hi);
}

}  // namespace

FunctionProblem::FunctionProblem(Function f, std::vector<double> lo, std::vector<double> hi,
                                 std::vector<double> x0, bool block_per_variable)
    : f_(std::move(f)), lo_(std::move(lo)), hi_(std::move(hi)), x_(std::move(x0)) {
  if (lo_.size() != x_.size() || hi_.size() != x_.size()) throw std::logic_error("bounds and x0 differ in size");
  if (block_per_variable)
    for (std::size_t i = 0; i < x_.size(); ++i) blocks_.push_back({i});
  else {
    blocks_.emplace_back(x_.size());
    for (std::size_t i = 0; i < x_.size(); ++i) blocks_[0][i] = i;
  }
  fx_ = f_(x_);
}

std::optional<double> FunctionProblem::propose(std::size_t b, std::span<const double> trial) {
  trial_x_ = x_;
  for (std::size_t j = 0; j < blocks_[b].size(); ++j) trial_x_[blocks_[b][j]] = trial[j];
  trial_f_ = f_(trial_x_);
  if (!std::isfinite(trial_f_)) return std::nullopt;
  return trial_f_;
}

void FunctionProblem::accept() {
  x_ = trial_x_;
  fx_ = trial_f_;
}

bool FunctionProblem::set_point(std::span<const double> x) {
  x_.assign(x.begin(), x.end());
  fx_ = f_(x_);
  return std::isfinite(fx_);
}

std::vector<double> gaussian_start(std::span<const double> lo, std::span<const double> hi, std::uint64_t seed) {
  Rng r = make_rng(seed);
  std::vector<double> x(lo.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = std::clamp(0.5 * (lo[i] + hi[i]) + gsl_ran_gaussian(r.get(), (hi[i] - lo[i]) / 6), lo[i], hi[i]);
  return x;
}

HroResult heuristic_random_optimize(BlockProblem& p, const HroOptions& o, const HroState* resume) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  Rng rng = make_rng(o.seed);
  const std::size_t n = p.dimension();
  HroResult res;
  HroState& s = res.state;
  if (resume) {
    s = *resume;
    require(s.x.size() == n && s.sigma.size() == n, "checkpoint", "state", "does not match the problem (its size)");
    require(p.set_point(s.x), "checkpoint", "state.x", "the saved point is infeasible");
    from_hex(s.rng_state, gsl_rng_state(rng.get()), gsl_rng_size(rng.get()));
  } else {
    s.x = p.point();
    s.sigma.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.sigma[i] = o.initial_step * (p.upper(i) - p.lower(i));
  }
  // With shared steps only the first `period` entries of sigma are used.
  auto step = [&](std::size_t i) -> double& { return s.sigma[o.shared_step_period ? i % o.shared_step_period : i]; };
  s.goal = p.value();
  const double base_seconds = s.seconds;
  std::vector<double> trial;
  auto elapsed = [&] { return base_seconds + std::chrono::duration<double>(clock::now() - t0).count(); };
  // The schedule's progress: the larger budget fraction used (a clock read every 64 evaluations).
  const bool eval_budget = o.max_evals != std::numeric_limits<std::uint64_t>::max() && o.max_evals > 0;
  double seconds_now = s.seconds;
  auto progress = [&] {
    double f = eval_budget ? double(s.evals) / double(o.max_evals) : 0.0;
    if (o.max_seconds > 0) f = std::max(f, seconds_now / o.max_seconds);
    return std::min(f, 1.0);
  };
  double slack = -1;
  res.stop_reason = "evaluations";
  while (s.evals < o.max_evals) {
    if (s.goal <= o.target) { res.stop_reason = "target"; break; }
    if (o.stall_evals && s.evals - s.last_improvement >= o.stall_evals) { res.stop_reason = "stall"; break; }
    if (o.stop && o.stop->load(std::memory_order_relaxed)) { res.stop_reason = "interrupted"; break; }
    if ((s.evals & 63) == 0 && o.max_seconds > 0) {
      seconds_now = elapsed();
      if (seconds_now >= o.max_seconds) { res.stop_reason = "time"; break; }
    }
    if (o.refresh_evals && s.evals > 0 && s.evals % o.refresh_evals == 0) {
      s.refresh_progress = progress();
      p.refresh(s.evals / o.refresh_evals, s.refresh_progress);
      s.goal = p.value();
      s.last_improvement = s.evals;  // a new sample set: measure stalls afresh
    }
    const double threshold = o.threshold > 0 ? o.threshold * (1.0 - progress()) : 0.0;
    if (threshold != slack) p.accept_worse_by(slack = threshold);
    const std::size_t b = gsl_rng_uniform_int(rng.get(), static_cast<unsigned long>(p.blocks()));
    const auto vars = p.block(b);
    trial.resize(vars.size());
    for (std::size_t j = 0; j < vars.size(); ++j) {
      const std::size_t i = vars[j];
      trial[j] = reflect(s.x[i] + step(i) * gsl_ran_gaussian_ziggurat(rng.get(), 1.0), p.lower(i), p.upper(i));
    }
    const std::optional<double> f = p.propose(b, trial);
    ++s.evals;
    const bool better = f && *f <= s.goal, ok = f && *f <= s.goal + threshold;
    for (std::size_t j = 0; j < vars.size(); ++j) {
      const std::size_t i = vars[j];
      const double range = p.upper(i) - p.lower(i);
      step(i) = std::clamp(step(i) * (better ? o.grow : o.shrink), o.min_step * range, o.max_step * range);
    }
    if (ok) {
      p.accept();
      if (*f < s.goal) s.last_improvement = s.evals;
      s.goal = *f;
      for (std::size_t j = 0; j < vars.size(); ++j) s.x[vars[j]] = trial[j];
      ++s.accepted;
    }
    if (o.progress && (s.evals & 1023) == 0) o.progress(s.evals, s.goal);
  }
  s.seconds = elapsed();
  s.rng_state = to_hex(gsl_rng_state(rng.get()), gsl_rng_size(rng.get()));
  return res;
}

}  // namespace qsphere::optimize
