// Incremental depth-histogram goal for statistically similar particles. Normalised units.
// Thread-safety: single-threaded object (the full recount uses the TBB caster).
#include "optimize/shape_problem.hpp"
#include "optimize/top_two.hpp"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "geometry/base/histogram.hpp"
#include "geometry/union/outer_surface.hpp"
#include "geometry/rays/radial_depth.hpp"
#include "geometry/model/sphere_grid.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"

namespace qsphere::optimize {

namespace {
// Cone membership is decided with this angular margin (radians), so a sphere the exact kernel
// sees is always listed; the kernel then decides.
constexpr double kConeMargin = 1e-9;
}  // namespace

ShapeBounds shape_bounds(const ReferenceHistogram& ref, const ShapeOptions& o) {
  require(o.n >= 4, "ShapeOptions", "n", "the shape problem needs at least 4 subspheres");
  const double rc = ref.radius * std::sqrt(double(ref.n) / double(o.n));
  ShapeBounds b;
  b.r_c = rc;
  b.r_min = o.r_min > 0 ? o.r_min : 0.5 * rc;
  b.r_max = o.r_max > 0 ? o.r_max : std::min(1.5 * rc, 0.9);
  b.sink_max = o.sink_max > 0 ? o.sink_max : 2 * ref.depth;
  require(b.r_min < b.r_max, "ShapeOptions", "r_min", "must be below the upper radius bound " + std::to_string(b.r_max));
  require(b.r_max + b.sink_max < 1.0, "ShapeOptions", "r_max", "radius and sink bounds leave no room inside R");
  const double spacing = std::sqrt(4 * std::numbers::pi / double(o.n));
  b.tangential_max = o.tangential_max > 0 ? o.tangential_max : 0.25 * spacing;
  return b;
}

ShapeProblem::ShapeProblem(const ReferenceHistogram& ref, const ShapeOptions& o, std::uint64_t seed,
                           const ContactMatch* contact)
    : o_(o), ref_(ref), n_(o.n) {
  const ShapeBounds bounds = shape_bounds(ref, o);
  if (ref.edges.size() < 2 || ref.p.size() + 1 != ref.edges.size()) throw std::logic_error("bad reference histogram");
  require(o.rays >= 1000, "ShapeOptions", "rays", "at least 1000 training directions");
  require(o.rays_start == 0 || o.rays_start >= 1000, "ShapeOptions", "rays_start", "at least 1000 training directions");
  const double rc = bounds.r_c;
  const double rmin = bounds.r_min, rmax = bounds.r_max, smax = bounds.sink_max;
  per_ = o.free_directions ? 4 : 2;
  const double tmax = bounds.tangential_max;
  lo_ = {rmin, 0.0};
  hi_ = {rmax, smax};
  if (o.free_directions) {
    lo_.insert(lo_.end(), {-tmax, -tmax});
    hi_.insert(hi_.end(), {tmax, tmax});
  }
  threshold_ = 1.0 - rmin;
  node_ = fibonacci_nodes(n_);
  for (const auto& nd : node_) {
    e1_.push_back(nd.unitOrthogonal());
    e2_.push_back(nd.cross(e1_.back()));
  }
  blocks_.resize(n_);
  for (std::size_t k = 0; k < n_; ++k)
    for (std::size_t j = 0; j < per_; ++j) blocks_[k].push_back(k * per_ + j);
  seed_ = seed;
  if (contact && contact->match != Match::depth) {
    contact_.emplace(contact->reference, contact->options, rmin, seed);
    depth_weight_ = contact->match == Match::both ? 1.0 : 0.0;
    contact_weight_ = contact->match == Match::both ? contact->weight : 1.0;
  }
  rays_ = rays_at(0.0);
  set_directions(Eigen::Matrix3d::Identity());

  // Gaussian random start.
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> rng(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  gsl_rng_set(rng.get(), static_cast<unsigned long>(seed));
  x_.assign(n_ * per_, 0.0);
  for (std::size_t k = 0; k < n_; ++k) {
    x_[k * per_] = std::clamp(rc + gsl_ran_gaussian(rng.get(), 0.1 * rc), rmin, rmax);
    x_[k * per_ + 1] = k == 0 ? 0.0 : std::min(std::abs(gsl_ran_gaussian(rng.get(), smax / 4)), smax);
    if (o.free_directions) {
      x_[k * per_ + 2] = std::clamp(gsl_ran_gaussian(rng.get(), tmax / 4), -tmax, tmax);
      x_[k * per_ + 3] = std::clamp(gsl_ran_gaussian(rng.get(), tmax / 4), -tmax, tmax);
    }
  }
  for (int attempt = 0;; ++attempt) {
    if (set_point(x_)) break;
    require(attempt < 40, "ShapeOptions", "r_max", "no feasible start after 40 radius increases of 5 %: widen the radius bounds");
    for (std::size_t k = 0; k < n_; ++k) x_[k * per_] = std::min(x_[k * per_] * 1.05, rmax);
  }
}

void ShapeProblem::set_directions(const Eigen::Matrix3d& rot) {
  std::vector<Eigen::Vector3d> fib = fibonacci_nodes(rays_);
  for (auto& d : fib) d = rot * d;
  dir_.assign(std::move(fib));
}

std::uint64_t ShapeProblem::rays_at(double progress) const {
  const double r0 = double(o_.rays_start ? std::min(o_.rays_start, o_.rays) : o_.rays), r1 = double(o_.rays);
  return std::uint64_t(std::llround(r0 * std::pow(r1 / r0, std::clamp(progress, 0.0, 1.0))));
}

void ShapeProblem::refresh(std::uint64_t epoch, double progress) {
  rays_ = rays_at(progress);
  epoch_ = epoch;
  // A uniformly random rotation from a random unit quaternion (counter RNG: seed, epoch).
  // (uniform in the unit 4-ball by rejection, then normalised: uniform on S³, i.e. Haar on SO(3))
  double q[4], n2 = 0;
  for (std::uint64_t attempt = 0;; ++attempt) {
    n2 = 0;
    for (int i = 0; i < 4; ++i) {
      q[i] = 2 * counter_uniform(seed_ ^ 0x5eedULL, epoch, 4 * attempt + std::uint64_t(i)) - 1;
      n2 += q[i] * q[i];
    }
    if (n2 <= 1 && n2 > 1e-6) break;
  }
  const Eigen::Quaterniond qq(q[0], q[1], q[2], q[3]);
  set_directions(qq.normalized().toRotationMatrix());
  rebuild();
}

PackedSphere ShapeProblem::sphere_of(std::size_t k, std::span<const double> v) const {
  Eigen::Vector3d d = node_[k];
  if (per_ == 4) d = (node_[k] + v[2] * e1_[k] + v[3] * e2_[k]).normalized();
  const double r = v[0], a = 1.0 - v[0] - v[1];
  return {a * d.x(), a * d.y(), a * d.z(), r};
}

int ShapeProblem::bin_of(double rho) const {
  const int B = int(ref_.p.size());
  if (rho < 0) return B + 1;  // deep (beyond r_min) or a hole
  const double z = 1.0 - rho, lo = ref_.edges.front(), hi = ref_.edges.back();
  if (z > hi) return B;
  return std::clamp(int((z - lo) / (hi - lo) * B), 0, B - 1);
}

// Directions where s reaches beyond the threshold: a cap about X̂ of half-angle γ with
// cos γ = (a² + T² − r²)/(2aT), or the whole visible cone when T is below the tangent distance.
void ShapeProblem::cone_dirs(const PackedSphere& s, std::vector<std::uint32_t>& out) const {
  out.clear();
  const Eigen::Vector3d X(s.x, s.y, s.z);
  const double a = X.norm(), r = s.r, T = threshold_;
  if (a + r < T) return;
  double cos_g = -1.0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  if (a > 0) {
    axis = X / a;
    if (a > r && T * T <= a * a - r * r) cos_g = std::sqrt(1 - (r / a) * (r / a));
    else cos_g = std::clamp((a * a + T * T - r * r) / (2 * a * T), -1.0, 1.0);
  }
  dir_.cap(axis, std::acos(cos_g) + kConeMargin, out);
}

bool ShapeProblem::silhouettes_ok(std::size_t k, const PackedSphere& trial) const {
  auto sphere = [&](std::size_t j) {
    const PackedSphere& p = j == k ? trial : sph_[j];
    return Sphere{Eigen::Vector3d(p.x, p.y, p.z), p.r};
  };
  auto overlaps = [&](const Sphere& a, const Sphere& b) {
    return (a.centre - b.centre).norm() < a.radius + b.radius;
  };
  const Sphere new_k = sphere(k), old_k{Eigen::Vector3d(sph_[k].x, sph_[k].y, sph_[k].z), sph_[k].r};
  // Only k's own silhouette and those the old k helped to cover can become exposed.
  std::vector<std::size_t> check{k};
  for (std::size_t j = 0; j < n_; ++j)
    if (j != k && overlaps(sphere(j), old_k)) check.push_back(j);

  std::vector<Sphere>& all = scratch_spheres_;  // reused: no allocation per checked trial
  all.resize(n_);
  for (std::size_t j = 0; j < n_; ++j) all[j] = sphere(j);
  std::vector<const Sphere*>& others = scratch_others_;
  // The current point is feasible, so only where the old k covered and the new one does not can
  // the others' silhouettes and creases have become exposed: only there are they examined.
  const MovedBall moved{old_k, new_k};
  for (std::size_t m : check) {
    others.clear();
    for (std::size_t j = 0; j < n_; ++j)
      if (j != m && overlaps(all[j], all[m])) others.push_back(&all[j]);
    if (silhouette_exposed(all[m], others, m == k ? nullptr : &moved)) return false;
  }
  // Overhangs: the creases of the new k, and creases of other pairs that the old k crossed.
  auto crease_ok = [&](std::size_t i, std::size_t j, const MovedBall* within) {
    others.clear();
    for (std::size_t l = 0; l < n_; ++l)
      if (l != i && l != j && overlaps(all[l], all[i]) && overlaps(all[l], all[j])) others.push_back(&all[l]);
    return !crease_folds(all[i], all[j], others, within);
  };
  for (std::size_t j = 0; j < n_; ++j)
    if (j != k && overlaps(all[j], new_k) && !crease_ok(k, j, nullptr)) return false;
  for (std::size_t a = 1; a < check.size(); ++a)
    for (std::size_t b = a + 1; b < check.size(); ++b) {
      const std::size_t i = check[a], j = check[b];
      if (!overlaps(all[i], all[j])) continue;
      const auto c = crease_circle(all[i], all[j]);
      if (!c) continue;
      // Only a crease that passed through the old k can have uncovered a fold.
      const Eigen::Vector3d w = old_k.centre - c->centre;
      const double along = w.dot(c->axis), radial = (w - along * c->axis).norm();
      if (std::hypot(along, radial - c->radius) >= old_k.radius) continue;
      if (!crease_ok(i, j, &moved)) return false;
    }
  return true;
}

void ShapeProblem::rebuild() {
  sph_.resize(n_);
  cone_.assign(n_, {});
  cover_.assign(dir_.size(), {});
  touching_ = 0;
  for (std::size_t k = 0; k < n_; ++k) {
    sph_[k] = sphere_of(k, std::span<const double>(x_.data() + k * per_, per_));
    touching_ += x_[k * per_ + 1] <= 1e-12;
    cone_dirs(sph_[k], cone_[k]);
    for (auto u : cone_[k]) cover_[u].push_back(std::uint32_t(k));
  }
  const int B = int(ref_.p.size());
  counts_.assign(B + 2, 0);
  best_.assign(dir_.size(), -1.0);
  second_.assign(dir_.size(), -1.0);
  owner_.assign(dir_.size(), kNoSphere);
  second_owner_.assign(dir_.size(), kNoSphere);
  for (std::size_t u = 0; u < dir_.size(); ++u) {
    for (auto j : cover_[u]) {
      offer_top_two(exit_eff(u, sph_[j]), j, best_[u], owner_[u], second_[u], second_owner_[u]);
    }
    counts_[bin_of(best_[u])]++;
  }
  depth_goal_ = goal_ = goal_of(counts_);
  if (contact_) {
    contact_->rebuild(sph_, epoch_);
    goal_ = depth_weight_ * depth_goal_ + contact_weight_ * contact_->goal();
  }
}

bool ShapeProblem::set_point(std::span<const double> x) {
  if (x.size() != x_.size()) return false;
  x_.assign(x.begin(), x.end());
  rebuild();
  if (counts_.back() != 0 || touching_ == 0 || (contact_ && contact_->deep())) return false;
  std::vector<Sphere> all(n_);
  for (std::size_t j = 0; j < n_; ++j) all[j] = {Eigen::Vector3d(sph_[j].x, sph_[j].y, sph_[j].z), sph_[j].r};
  // The exact arrangement: no hole, cliff or overhang anywhere.
  const OuterSurface s = outer_surface(particle());
  return s.exposed_silhouette_arcs == 0 && s.overhang_crease_arcs == 0;
}

double ShapeProblem::goal_of(const std::vector<std::int64_t>& c) const {
  return histogram_l1(std::span<const double>(ref_.p), std::span<const std::int64_t>(c), double(dir_.size()));
}

std::optional<double> ShapeProblem::propose(std::size_t k, std::span<const double> v) {
  changes_.clear();
  trial_k_ = k;
  trial_vars_.assign(v.begin(), v.end());
  trial_sphere_ = sphere_of(k, v);
  // Touching: the last subsphere at s = 0 may not move inwards.
  const bool was_touching = x_[k * per_ + 1] <= 1e-12, touches = v[1] <= 1e-12;
  if (was_touching && !touches && touching_ == 1) return std::nullopt;
  cone_dirs(trial_sphere_, trial_cone_);
  trial_counts_ = counts_;
  auto visit = [&](std::uint32_t u) {
    const double rk = exit_eff(u, trial_sphere_);
    Change c{u, best_[u], second_[u], owner_[u], second_owner_[u]};
    const auto others = [&](auto offer) {
      for (auto j : cover_[u])
        if (j != k) offer(exit_eff(u, sph_[j]), j);
    };
    if (!update_top_two(rk, std::uint32_t(k), c.best, c.owner, c.second, c.second_owner, -1.0, kNoSphere, others)) return;
    const int ob = bin_of(best_[u]), nb = bin_of(c.best);
    if (ob != nb) {
      trial_counts_[ob]--;
      trial_counts_[nb]++;
    }
    changes_.push_back(c);
  };
  // Both cone lists are sorted: visit their union once each, in index order.
  const auto& a = cone_[k];
  const auto& b = trial_cone_;
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i] < b[j])) visit(a[i++]);
    else if (i == a.size() || b[j] < a[i]) visit(b[j++]);
    else { visit(a[i++]); ++j; }
  }
  if (trial_counts_.back() != 0) return std::nullopt;  // a dent below r_min, or a hole
  trial_depth_ = trial_goal_ = goal_of(trial_counts_);
  if (contact_) {
    const std::optional<double> c = contact_->propose(k, trial_sphere_);
    if (!c) return std::nullopt;  // a dent far below r_min in a contact direction
    trial_goal_ = depth_weight_ * trial_depth_ + contact_weight_ * *c;
  }
  // The exact hole, cliff and overhang checks cost far more than the goal: a trial the optimiser
  // will reject anyway (worse than the current point by more than the slack) skips them.
  if (trial_goal_ <= goal_ + slack_ && !silhouettes_ok(k, trial_sphere_)) return std::nullopt;
  return trial_goal_;
}

void ShapeProblem::accept() {
  const std::size_t k = trial_k_;
  for (const Change& c : changes_) {
    best_[c.u] = c.best;
    second_[c.u] = c.second;
    owner_[c.u] = c.owner;
    second_owner_[c.u] = c.second_owner;
  }
  for (auto u : cone_[k]) {
    auto& cv = cover_[u];
    cv.erase(std::find(cv.begin(), cv.end(), std::uint32_t(k)));
  }
  for (auto u : trial_cone_) cover_[u].push_back(std::uint32_t(k));
  std::swap(cone_[k], trial_cone_);
  const bool was_touching = x_[k * per_ + 1] <= 1e-12;
  for (std::size_t j = 0; j < per_; ++j) x_[k * per_ + j] = trial_vars_[j];
  touching_ += (x_[k * per_ + 1] <= 1e-12) - was_touching;
  sph_[k] = trial_sphere_;
  counts_ = trial_counts_;
  goal_ = trial_goal_;
  depth_goal_ = trial_depth_;
  if (contact_) contact_->accept();
}

Particle ShapeProblem::particle() const {
  Particle p;
  for (const auto& s : sph_) p.spheres.push_back({Eigen::Vector3d(s.x, s.y, s.z), s.r});
  return p;
}

std::vector<std::int64_t> ShapeProblem::full_counts() const {
  const RayCaster caster(particle());
  std::vector<double> rho(dir_.size());
  caster.cast(dir_.directions(), rho);
  std::vector<std::int64_t> c(ref_.p.size() + 2, 0);
  for (double r : rho) c[bin_of(std::isnan(r) || r < threshold_ ? -1.0 : r)]++;
  return c;
}

}  // namespace qsphere::optimize
