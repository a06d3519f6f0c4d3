// Balls fitted to a mesh solid: greedy inscribed balls, refined on the exact symmetric
// difference; counts grown to a target. The mesh's unit and frame. Thread-safety: see header.
#include "optimize/solid_fit.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>

#include "geometry/base/error.hpp"
#include "geometry/mesh/triangle_measures.hpp"
#include "optimize/heuristic_random.hpp"

namespace qsphere::optimize {

namespace {

// The balls as a block problem: block k = (x, y, z, r) of ball k, the goal |U △ M| / |M|.
class FitProblem final : public BlockProblem {
 public:
  FitProblem(const SolidOverlapper& overlap, std::vector<Sphere> balls, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
             double r_min, double r_max)
      : overlap_(overlap), volume_(overlap.solid_volume()) {
    for (std::size_t k = 0; k < balls.size(); ++k) {
      blocks_.push_back({4 * k, 4 * k + 1, 4 * k + 2, 4 * k + 3});
      for (int c = 0; c < 3; ++c) lo_.push_back(lo[c]), hi_.push_back(hi[c]);
      lo_.push_back(r_min);
      hi_.push_back(r_max);
    }
    reset(balls);
  }
  std::size_t dimension() const override { return 4 * balls_.size(); }
  std::size_t blocks() const override { return blocks_.size(); }
  std::span<const std::size_t> block(std::size_t b) const override { return blocks_[b]; }
  double lower(std::size_t i) const override { return lo_[i]; }
  double upper(std::size_t i) const override { return hi_[i]; }
  std::vector<double> point() const override {
    std::vector<double> x;
    for (const Sphere& s : balls_) x.insert(x.end(), {s.centre.x(), s.centre.y(), s.centre.z(), s.radius});
    return x;
  }
  // A state whose arrangement failed its check (an infinite bound) counts as worse than any
  // checked one, so the search leaves it: a move that recomputes the failing spheres is taken.
  double value() const override {
    const UnionSolidOverlap& o = state_->current();
    return std::isfinite(o.error) ? o.symmetric_difference / volume_ : INFINITY;
  }
  // One ball's move: the incremental overlap recomputes its neighbourhood only.
  std::optional<double> propose(std::size_t b, std::span<const double> v) override {
    trial_k_ = b;
    trial_ = {Eigen::Vector3d(v[0], v[1], v[2]), v[3]};
    const UnionSolidOverlap o = state_->propose(b, trial_);
    // An arrangement the check refused (an infinite bound): the trial is not taken.
    if (!std::isfinite(o.error)) return std::nullopt;
    // (A finite trial from a failing state is better than it, whatever its value says.)
    return o.symmetric_difference / volume_;
  }
  void accept() override {
    state_->accept();
    balls_[trial_k_] = trial_;
  }
  bool set_point(std::span<const double> x) override {
    std::vector<Sphere> b(balls_.size());
    for (std::size_t k = 0; k < b.size(); ++k) b[k] = {Eigen::Vector3d(x[4 * k], x[4 * k + 1], x[4 * k + 2]), x[4 * k + 3]};
    reset(b);
    return true;
  }
  const std::vector<Sphere>& balls() const { return balls_; }
  Eigen::Vector4d gradient(std::size_t k) const { return state_->gradient(k) / volume_; }

 private:
  void reset(const std::vector<Sphere>& b) {
    balls_ = b;
    // The integrator's budget per boundary arc: 1e-14 of |M|, far below any difference the
    // search compares (a fit has at most ~10^6 arcs).
    state_ = std::make_unique<SolidOverlapState>(overlap_, balls_, 1e-14 * volume_);
  }
  const SolidOverlapper& overlap_;
  double volume_;
  std::vector<Sphere> balls_;
  std::unique_ptr<SolidOverlapState> state_;
  std::size_t trial_k_ = 0;
  Sphere trial_;
  std::vector<std::vector<std::size_t>> blocks_;
  std::vector<double> lo_, hi_;
};

// Block gradient descent on the exact goal: ball after ball, a step of length h_k along the
// negative gradient of its (x, y, z, r), kept when the goal drops (h_k × 1.5), else undone
// (h_k × 0.5); a ball whose step falls below 1e-7 of the box rests until a neighbour's move
// changes its gradient (every ball wakes when any accepted move has happened in a sweep). One
// evaluation per step; deterministic. Returns the evaluations used; stops at the budget, the
// deadline, `stop`, the target, or when every ball rests.
struct DescentResult {
  std::uint64_t evals = 0;
  bool interrupted = false, reached = false;
};

DescentResult descend(FitProblem& p, std::uint64_t budget, double seconds, double target, double scale,
                      const std::atomic<bool>* stop) {
  DescentResult out;
  const std::size_t n = p.blocks();
  std::vector<double> h(n);
  const auto& b0 = p.balls();
  for (std::size_t k = 0; k < n; ++k) h[k] = 0.1 * b0[k].radius;
  const double h_min = 1e-7 * scale;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    bool moved = false, active = false;
    for (std::size_t k = 0; k < n; ++k) {
      if (out.evals >= budget) return out;
      if (seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= seconds) return out;
      if (stop && stop->load()) {
        out.interrupted = true;
        return out;
      }
      if (p.value() <= target) {
        out.reached = true;
        return out;
      }
      if (h[k] < h_min) continue;
      active = true;
      const Eigen::Vector4d g = p.gradient(k);
      const double gn = g.norm();
      if (!(gn > 0)) {
        h[k] = 0;
        continue;
      }
      const Sphere& s = p.balls()[k];
      double v[4] = {s.centre.x(), s.centre.y(), s.centre.z(), s.radius};
      for (int c = 0; c < 4; ++c) v[c] = std::clamp(v[c] - h[k] * g[c] / gn, p.lower(4 * k + c), p.upper(4 * k + c));
      const double before = p.value();
      const std::optional<double> f = p.propose(k, v);
      ++out.evals;
      if (f && *f < before) {
        p.accept();
        h[k] *= 1.5;
        moved = true;
      } else {
        h[k] *= 0.5;
      }
    }
    if (!active) return out;
    if (moved)
      for (double& x : h) x = std::max(x, 4 * h_min);  // a neighbour moved: the resting balls look again
  }
}

// A candidate ball grown to a maximal inscribed ball: its centre climbs the distance to the
// surface (central differences, step halving at the medial ridge, where the distance stops
// rising) until it sits on the medial axis; at most 40 steps, each ~7 distance queries. A grid
// point seldom lies on the medial axis (the ring of a torus, the axis of an ellipsoid), and the
// ball there is what the refinement would otherwise have to find.
Sphere grow_inscribed(const SolidOverlapper& solid, Sphere b) {
  double eta = 0.5 * b.radius;
  for (int it = 0; it < 40 && eta > 1e-3 * b.radius; ++it) {
    const double h = 1e-3 * b.radius;
    Eigen::Vector3d g;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d up = b.centre, down = b.centre;
      up[c] += h;
      down[c] -= h;
      // (within b.radius + h of the surface: the distance is 1-Lipschitz)
      g[c] = (solid.distance_to_surface(up, b.radius + h) - solid.distance_to_surface(down, b.radius + h)) / (2 * h);
    }
    if (!(g.norm() > 1e-6)) break;  // on the ridge
    const Eigen::Vector3d x = b.centre + eta * g.normalized();
    const double d = solid.contains(x) ? solid.distance_to_surface(x, b.radius + eta) : 0.0;
    if (d > b.radius) b = {x, d};
    else eta *= 0.5;
  }
  return b;
}

// Interior candidates: grid points inside M with their inscribed radius.
struct Candidates {
  std::vector<Sphere> balls;
  double spacing = 0;
};

Candidates interior_candidates(const SolidMesh& m, const SolidOverlapper& solid, double volume, std::size_t count) {
  Eigen::Vector3d lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  Candidates c;
  c.spacing = std::cbrt(volume / double(std::max<std::size_t>(1, count)));
  const Eigen::Vector3d ext = hi - lo;
  int n[3];
  // The grid over the box: spacing from the solid's volume, widened when the box is mostly
  // outside the solid (a thin or hollow shape) so the grid stays within 50 times the count.
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::floor(ext[a] / c.spacing));
  if (cells > 50.0 * double(count)) c.spacing *= std::cbrt(cells / (50.0 * double(count)));
  for (int a = 0; a < 3; ++a) n[a] = int(std::clamp(std::floor(ext[a] / c.spacing), 1.0, 1e6));
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k)
        pts.push_back(lo + Eigen::Vector3d((i + 0.5) * ext.x() / n[0], (j + 0.5) * ext.y() / n[1], (k + 0.5) * ext.z() / n[2]));
  std::vector<double> r(pts.size(), -1.0);
  tbb::parallel_for(std::size_t(0), pts.size(), [&](std::size_t i) {
    if (solid.contains(pts[i])) r[i] = solid.distance_to_surface(pts[i]);
  });
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (r[i] > 0) c.balls.push_back({pts[i], r[i]});
  return c;
}

// Lazy greedy cover of the candidates: the next ball is the candidate covering the most
// candidates no earlier pick covers (ties: the larger ball, then the lower index).
class GreedyCover {
 public:
  explicit GreedyCover(const Candidates& c) : c_(c), covered_(c.balls.size(), 0) {
    const auto& b = c.balls;
    members_.resize(b.size());
    tbb::parallel_for(std::size_t(0), b.size(), [&](std::size_t i) {
      for (std::uint32_t j = 0; j < b.size(); ++j)
        if ((b[j].centre - b[i].centre).squaredNorm() <= b[i].radius * b[i].radius) members_[i].push_back(j);
    });
    for (std::uint32_t i = 0; i < b.size(); ++i) heap_.push({members_[i].size(), b[i].radius, i});
  }
  /// The next ball, or nullopt when every candidate is covered.
  std::optional<Sphere> next() {
    while (!heap_.empty()) {
      Entry e = heap_.top();
      heap_.pop();
      std::size_t gain = 0;
      for (std::uint32_t j : members_[e.i]) gain += !covered_[j];
      if (gain == 0) continue;
      if (gain < e.gain) {  // stale: re-queue with its current gain
        e.gain = gain;
        heap_.push(e);
        continue;
      }
      for (std::uint32_t j : members_[e.i]) covered_[j] = 1;
      return c_.balls[e.i];
    }
    return std::nullopt;
  }

 private:
  struct Entry {
    std::size_t gain;
    double radius;
    std::uint32_t i;
    bool operator<(const Entry& o) const {
      if (gain != o.gain) return gain < o.gain;
      if (radius != o.radius) return radius < o.radius;
      return i > o.i;
    }
  };
  const Candidates& c_;
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<char> covered_;
  std::priority_queue<Entry> heap_;
};

}  // namespace

SolidFitResult fit_solid(const SolidMesh& m, const SolidFitOptions& o) {
  require(o.n > 0 || o.target > 0, "SolidFitOptions", "n", "give a sphere count or a target");
  require(o.target >= 0 && o.target < 2, "SolidFitOptions", "target", "must be in [0, 2) (|U △ M| / |M|)");
  require(o.evals_per_n > 0 || o.seconds_per_n > 0, "SolidFitOptions", "evals_per_n", "give an evaluation or a time budget");
  // The greedy cover lists, per candidate, the candidates its ball holds: O(candidates²).
  require(o.candidates >= 8 && o.candidates <= 10000, "SolidFitOptions", "candidates", "must be from 8 to 10000");
  require(o.max_n >= 1 && o.max_n <= 10000, "SolidFitOptions", "max_n", "must be from 1 to 10000");
  require(o.n <= 10000, "SolidFitOptions", "n", "must be at most 10000 (the start draws on at most 10^4 inscribed candidates)");
  const SolidMassProperties mp = solid_mass_properties(m);
  Eigen::Vector3d lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const SolidOverlapper overlap(m);
  const Candidates cand = interior_candidates(m, overlap, mp.volume, o.candidates);
  if (cand.balls.empty())
    throw InputError("SolidFitOptions", "candidates", "no point of a grid of " + std::to_string(o.candidates) +
                                                          " candidates lies inside the solid: use more candidates");
  GreedyCover greedy(cand);
  // Centres may leave the solid's box by a tenth; radii from a tenth of the grid spacing to the
  // box's half-diagonal.
  const Eigen::Vector3d pad = 0.1 * (hi - lo);
  const double r_min = 0.1 * cand.spacing, r_max = 0.5 * (hi - lo).norm();
  SolidFitResult out;
  // Each count starts afresh from the first n greedy picks (a fit of n balls, not the previous
  // count's refined balls plus one: those sit in a local optimum tuned for n − 1), so the curve is
  // the error of an n-ball fit at each n.
  std::vector<Sphere> picks, balls, best;
  double best_goal = INFINITY;
  const std::size_t first = o.n > 0 ? o.n : 1, last = o.n > 0 ? o.n : o.max_n;
  for (std::size_t n = first; n <= last; ++n) {
    while (picks.size() < n) {
      const std::optional<Sphere> s = greedy.next();
      if (!s) break;
      // Grown to the medial axis, unless that lands on an earlier pick (two grid points beside
      // one ridge point): then the pick as it was.
      const Sphere grown = grow_inscribed(overlap, *s);
      const bool lands_on_earlier = std::any_of(picks.begin(), picks.end(), [&](const Sphere& q) {
        return (q.centre - grown.centre).norm() < 0.25 * std::min(q.radius, grown.radius);
      });
      picks.push_back(lands_on_earlier ? *s : grown);
    }
    balls.assign(picks.begin(), picks.begin() + std::ptrdiff_t(std::min(n, picks.size())));
    // More balls than distinct greedy picks (every candidate covered): copies of the picks, which
    // the refinement then moves apart.
    for (std::size_t k = 0; balls.size() < n; ++k) balls.push_back(picks[k % picks.size()]);
    FitProblem problem(overlap, balls, lo - pad, hi + pad, r_min, r_max);
    // Gradient descent first (most of the gain per evaluation), then the random search on what is
    // left of the budget, from where the descent stopped (it explores where the gradient cannot:
    // across tangencies and out of local minima).
    const auto t_count = std::chrono::steady_clock::now();
    const std::uint64_t budget = o.evals_per_n ? o.evals_per_n : std::numeric_limits<std::uint64_t>::max();
    const double target = o.n > 0 && o.target > 0 ? o.target : -INFINITY;
    const DescentResult dr = descend(problem, o.evals_per_n ? budget - budget / 4 : budget, o.seconds_per_n * 0.75, target,
                                     (hi - lo).norm(), o.stop);
    HroOptions ho;
    ho.seed = o.seed + 1000003 * n;
    ho.max_evals = budget - std::min(budget, dr.evals);
    ho.max_seconds = o.seconds_per_n > 0
                         ? std::max(1e-3, o.seconds_per_n - std::chrono::duration<double>(std::chrono::steady_clock::now() - t_count).count())
                         : 0;
    ho.initial_step = 0.02;
    ho.shared_step_period = 0;
    ho.target = o.n > 0 && o.target > 0 ? o.target : -INFINITY;
    ho.stop = o.stop;
    HroResult r;
    if (dr.interrupted || dr.reached || ho.max_evals == 0) {
      r.state.goal = problem.value();
      r.stop_reason = dr.interrupted ? "interrupted" : dr.reached ? "target" : "evaluations";
    } else {
      r = heuristic_random_optimize(problem, ho);
    }
    r.state.evals += dr.evals;
    balls = problem.balls();
    out.curve.push_back({n, r.state.goal, r.state.evals});
    if (o.on_count) o.on_count(out.curve.back());
    if (r.stop_reason == "interrupted") {
      // The best fit so far: this count's if it beats the last complete count's, else that one.
      if (!best.empty() && best_goal < r.state.goal) balls = best;
      out.stop_reason = "interrupted";
      break;
    }
    if (best.empty() || r.state.goal < best_goal) best = balls, best_goal = r.state.goal;
    if (o.target > 0 && r.state.goal <= o.target) {
      out.stop_reason = "target";
      break;
    }
    out.stop_reason = o.n > 0 ? "n" : "max_n";
  }
  out.spheres = balls;
  out.overlap = overlap(balls, 1e-10 * mp.volume);
  return out;
}

}  // namespace qsphere::optimize
