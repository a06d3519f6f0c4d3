// The paper's section-3 problem: N subspheres on the rays through the nodes of a grid, with random
// radii and distances, whose depth histogram on M sample directions matches a reference's
// (goal g = Σ_j |p_ref,j − p_j|, solid-angle measure), or with a ContactMatch what a wall sees
// of it as well (optimize/contact_term.hpp). Trials move one subsphere; the goal is updated
// incrementally from per-direction owner and runner-up. Normalised units (R = 1).
// Thread-safety: a ShapeProblem is used by one thread at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "geometry/model/particle.hpp"
#include "geometry/rays/sphere_exit.hpp"
#include "optimize/contact_term.hpp"
#include "optimize/direction_cells.hpp"
#include "optimize/heuristic_random.hpp"

namespace qsphere::optimize {

/// The reference's depth histogram: B bins over [edges.front(), edges.back()] = [0, z_max_ref].
struct ReferenceHistogram {
  std::vector<double> edges, p;
  double radius = 0.2;  ///< the reference's subsphere radius R_k/R
  std::size_t n = 300;  ///< and count
  double depth = 0.05;  ///< and depth band (max R − |X_k| − R_k)
};

struct ShapeOptions {
  std::size_t n = 160;
  std::uint64_t rays = 200000;  ///< training directions (spherical Fibonacci), at the end of the schedule
  /// Directions at the start; each refresh takes rays_start·(rays/rays_start)^progress, so early
  /// trials, far from the goal, are cheap and the last ones precise. 0: `rays` throughout.
  std::uint64_t rays_start = 0;
  /// Radius bounds; 0 = defaults [0.5, 1.5]·r_c (upper capped at 0.9), r_c = r_ref·√(N_ref/N),
  /// the radius that keeps the reference's coverage.
  double r_min = 0, r_max = 0;
  double sink_max = 0;          ///< bound of s_k = R − |X_k| − R_k; 0 = 2 × the reference's depth
  bool free_directions = false; ///< also a tangential displacement of X_k off its grid ray
  double tangential_max = 0;    ///< its bound per axis; 0 = a quarter of the node spacing
};

/// What the goal aims at: the depth histogram (the paper's goal), what the wall sees, or both.
enum class Match { depth, contact, both };

/// The contact side of the goal: g = g_depth (depth), g_contact (contact) or g_depth + W g_contact
/// (both), g_contact the ContactTerm's on its own training directions.
struct ContactMatch {
  ContactReference reference;
  ContactGoalOptions options;
  Match match = Match::both;
  double weight = 1;  ///< W (both)
};

/// The variables' bounds for `o` against `ref`, defaults filled in (/R): R_k ∈ [r_min, r_max],
/// s_k ∈ [0, sink_max], tangential offsets in [−tangential_max, tangential_max]. Throws
/// InputError ("ShapeOptions") when they leave no room inside R.
struct ShapeBounds {
  double r_c = 0;  ///< r_ref·√(N_ref/N): the radius that keeps the reference's coverage
  double r_min = 0, r_max = 0, sink_max = 0, tangential_max = 0;
};
ShapeBounds shape_bounds(const ReferenceHistogram& ref, const ShapeOptions& o);

/// Variables per subsphere k, in this order: R_k, s_k (and t1_k, t2_k with free directions);
/// X_k = (R − R_k − s_k)·normalise(node_k + t1 e1_k + t2 e2_k).
///
/// Constraints, each checked exactly: inside the envelope (s_k ≥ 0 by bounds);
/// touching it (min_k s_k = 0: the subsphere that touches keeps touching unless another does);
/// no hole and no cliff (no subsphere silhouette exposed: checked exactly for the moved sphere
/// and its neighbours); no dent deeper than the smallest allowed radius r_min (every sample
/// direction reaches ρ ≥ R − r_min). Directions are evaluated only where a subsphere reaches
/// beyond R − r_min, the only place it can be outermost in a feasible particle. Overhangs (crease
/// arcs facing O on one sphere only) are checked exactly for the creases the move touches, and of
/// the others' silhouettes and creases only what the moved subsphere uncovered (the current point
/// is feasible, so nothing else can have changed). The exact geometric checks run only for trials
/// the optimiser could accept (not worse than the current point by more than the slack,
/// accept_worse_by): the result is the same and evaluation ~6× faster.
class ShapeProblem final : public BlockProblem {
 public:
  /// Builds a feasible Gaussian random start from `seed` (radii N(r_c, 0.1 r_c), sinks
  /// |N(0, sink_max/4)| with s_0 = 0, clipped; radii grown 5 % at a time until feasible).
  /// `contact` (null: the depth goal alone) must outlive the problem.
  ShapeProblem(const ReferenceHistogram& ref, const ShapeOptions& o, std::uint64_t seed,
               const ContactMatch* contact = nullptr);

  std::size_t dimension() const override { return x_.size(); }
  std::size_t blocks() const override { return n_; }
  std::span<const std::size_t> block(std::size_t b) const override { return blocks_[b]; }
  double lower(std::size_t i) const override { return lo_[i % per_]; }
  double upper(std::size_t i) const override { return hi_[i % per_]; }
  std::vector<double> point() const override { return x_; }
  double value() const override { return goal_; }
  std::optional<double> propose(std::size_t b, std::span<const double> trial) override;
  void accept() override;
  bool set_point(std::span<const double> x) override;
  /// New training directions: rays_at(progress) of the Fibonacci set under a random rotation
  /// drawn from (seed, epoch).
  void refresh(std::uint64_t epoch, double progress) override;
  void accept_worse_by(double slack) override { slack_ = slack; }
  /// The ray schedule: rays_start·(rays/rays_start)^progress, rounded.
  std::uint64_t rays_at(double progress) const;

  Particle particle() const;
  /// Bin counts kept incrementally: B bins, then "beyond z_max_ref", then "deep or hole".
  const std::vector<std::int64_t>& counts() const { return counts_; }
  /// The same counts recomputed from scratch with the exact Embree caster.
  std::vector<std::int64_t> full_counts() const;
  double goal_of(const std::vector<std::int64_t>& counts) const;
  double depth_goal() const { return depth_goal_; }  ///< g_depth on the training rays
  /// g_contact on its training directions (0 without a contact goal) and the term itself.
  double contact_goal() const { return contact_ ? contact_->goal() : 0.0; }
  const ContactTerm* contact_term() const { return contact_ ? &*contact_ : nullptr; }
  const ShapeOptions& options() const { return o_; }
  double r_min() const { return lo_[0]; }
  double r_max() const { return hi_[0]; }
  double sink_max() const { return hi_[1]; }
  std::uint64_t rays() const { return dir_.size(); }  ///< in use now

 private:
  PackedSphere sphere_of(std::size_t k, std::span<const double> v) const;
  double exit_eff(std::size_t u, const PackedSphere& s) const {  // inline: the hot loop's kernel
    const double rho = sphere_exit(dir_[u].x(), dir_[u].y(), dir_[u].z(), s);
    return rho >= threshold_ ? rho : -1.0;
  }
  int bin_of(double rho) const;
  void cone_dirs(const PackedSphere& s, std::vector<std::uint32_t>& out) const;
  bool silhouettes_ok(std::size_t k, const PackedSphere& trial) const;
  void rebuild();

  void set_directions(const Eigen::Matrix3d& rotation);

  ShapeOptions o_;
  std::uint64_t seed_ = 0, rays_ = 0;
  ReferenceHistogram ref_;
  std::size_t n_ = 0, per_ = 2;
  double threshold_ = 0;  // R − r_min: ρ below it is "deep"
  std::vector<double> lo_, hi_, x_;
  std::vector<std::vector<std::size_t>> blocks_;
  std::vector<Eigen::Vector3d> node_, e1_, e2_;
  std::vector<PackedSphere> sph_;
  DirectionCells dir_;  // the training directions, cell by cell
  std::vector<double> best_, second_;
  std::vector<std::uint32_t> owner_, second_owner_;
  std::vector<std::vector<std::uint32_t>> cover_, cone_;
  std::vector<std::int64_t> counts_;
  double goal_ = 0, slack_ = 0, depth_goal_ = 0;
  std::optional<ContactTerm> contact_;  // a value: a ShapeProblem stays copyable
  double depth_weight_ = 1, contact_weight_ = 0;
  std::uint64_t epoch_ = 0;
  std::size_t touching_ = 0;
  // The pending proposal.
  struct Change {
    std::uint32_t u;
    double best, second;
    std::uint32_t owner, second_owner;
  };
  std::size_t trial_k_ = 0;
  PackedSphere trial_sphere_{};
  std::vector<double> trial_vars_;
  std::vector<Change> changes_;
  std::vector<std::int64_t> trial_counts_;
  std::vector<std::uint32_t> trial_cone_;
  double trial_goal_ = 0, trial_depth_ = 0;
  mutable std::vector<Sphere> scratch_spheres_;
  mutable std::vector<const Sphere*> scratch_others_;
};

}  // namespace qsphere::optimize
