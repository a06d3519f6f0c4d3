// The contact goal of impact-equivalent particles: how differently from a reference the wall
// would meet a candidate, from the single-contact predictions (dem/single_contact.hpp) on the
// training directions of the scene's orientation measure, kept incrementally as subspheres move.
// Geometry /R (the normalised particle, PackedSphere as in ShapeProblem); forces N, times s; body
// frame about the centre of mass. Thread-safety: a ContactTerm is used by one thread at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "dem/impact.hpp"
#include "dem/single_contact.hpp"
#include "geometry/model/direction_sampler.hpp"
#include "geometry/rays/sphere_exit.hpp"
#include "geometry/statistics/support.hpp"
#include "optimize/direction_cells.hpp"

namespace qsphere::optimize {

/// How a candidate meets the wall: its mass model must not depend on its shape (the scene's
/// enveloping-sphere or given mass), so one ContactBody serves every trial.
struct ContactGoalOptions {
  dem::ImpactOptions engine;  ///< the scene's engine options (for the reference's subspheres)
  double scale = 1;           ///< R in m
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();  ///< m, in the particle frame scaled by `scale`
  Measure measure = Measure::SolidAngle;  ///< the scene's orientation measure
  std::uint64_t directions = 100000;      ///< training directions (the measure's lattice)
  int bins = 1000;  ///< equal bins of the F_max and T_c grids (distribution distances)
};

/// The reference's side of the goal: equal-bin grids of F_max (N) and T_c (s) that hold every
/// value a candidate within the bounds can take, the reference's exact probabilities on them, its
/// multi-contact probability and its mean F_max and T_c (the goal's normalisers).
struct ContactReference {
  std::vector<double> f_edges, t_edges, f_p, t_p;
  double multi = 0, f_mean = 0, t_mean = 0;
};

/// g_contact = W₁(F)/F̄_ref + W₁(T)/T̄_ref + KS(F) + |P_multi − P_multi,ref|, with W₁ = Σ_j |C_j −
/// C_ref,j| Δ the L1 distance of the two CDFs on the grid (the Wasserstein-1 distance to within a
/// bin) and KS = max_j |C_j − C_ref,j|. Unlike the L1 distance of histograms, W₁ keeps falling
/// while the two distributions do not overlap (the means are matched first); KS then shapes the
/// F_max distribution, which W₁/F̄ weighs only by its small relative spread. f_p, t_p: bin
/// probabilities on ref's grids.
double contact_goal(const ContactReference& ref, std::span<const double> f_p, std::span<const double> t_p, double multi);

/// The largest distance between the CDFs of bin probabilities a and b (the Kolmogorov–Smirnov
/// distance on a grid).
double ks_distance(std::span<const double> a, std::span<const double> b);

/// The engine options of the normalised particle `p` under `o` (its subspheres scaled and shifted
/// to the centre of mass; mass, materials and effects those of o.engine).
dem::ImpactOptions candidate_engine(const ContactGoalOptions& o, const Particle& p);

/// The grids for candidates with radii in [r_min, r_max] and centres within 1 − r_min of O, and
/// the reference's exact distributions on them (contact_distribution), its multi-contact
/// probability and means (contact_statistics). `reference`: its support regions; its subspheres
/// must be o.engine's, in order.
ContactReference contact_reference(const SupportRegions& reference, const ContactGoalOptions& o, double r_min, double r_max);

/// The candidate's exact contact statistics against the reference: held-out values.
struct ContactHeldOut {
  double goal = 0;  ///< g_contact from exact distributions
  double f_mean = 0, t_mean = 0, multi = 0;  ///< the candidate's (N, s, probability)
  double f_mean_rel = 0, t_mean_rel = 0;     ///< candidate/reference − 1
  double ks_f = 0, ks_t = 0;                 ///< predicted KS distances of F_max and T_c
};
ContactHeldOut contact_heldout(const ContactReference& ref, const ContactGoalOptions& o, const Particle& candidate);

/// The incremental goal. Subsphere k can own the support, or come within the second-contact
/// clearing bound of it, only where h_k(d) = X_k·d + R_k ≥ floor: a cap about X̂_k. Each training
/// direction keeps the two largest supports among the caps that cover it, the owner's F_max and
/// T_c bins and the multi-contact criterion; a trial revisits only the directions of the moved
/// subsphere's old and new caps. A direction whose support minus its clearing bound falls below
/// the floor (a dent far deeper than the radius bound allows) makes the point infeasible.
class ContactTerm {
 public:
  /// For candidates whose radii are at least r_min (/R, the depth problem's dent bound); `seed`
  /// draws the rotations of the training directions.
  ContactTerm(const ContactReference& ref, const ContactGoalOptions& o, double r_min, std::uint64_t seed);

  /// Every direction's state for the subspheres `s` (epoch 0: the lattice itself; later epochs a
  /// random rotation of it, about z only for the paper's angles, whose measure only that keeps).
  void rebuild(std::span<const PackedSphere> s, std::uint64_t epoch);
  double goal() const { return goal_; }
  bool deep() const { return deep_ > 0; }
  /// g_contact with subsphere k moved to `trial`; nullopt when a direction becomes deep.
  std::optional<double> propose(std::size_t k, const PackedSphere& trial);
  void accept();

  /// What the goal is computed from: bin counts of F_max and T_c, multi-contact and deep directions.
  struct Tally {
    std::vector<std::int64_t> f, t;
    std::int64_t multi = 0, deep = 0;
    bool operator==(const Tally&) const = default;
  };
  Tally tally() const { return {f_, t_, multi_, deep_}; }
  /// The same recomputed from scratch over all subspheres in every direction (the test of the
  /// incremental state).
  Tally full_tally() const;
  std::size_t directions() const { return dir_.size(); }
  double floor() const { return floor_; }  ///< /R: the caps' support threshold

 private:
  struct State {
    double h1 = -1, h2 = -1, clear = 0;  // the two largest supports (/R), the owner's clearing bound (m)
    std::uint32_t o1 = kNoPatch, o2 = kNoPatch;
    std::int32_t fb = 0, tb = 0;
    bool multi = false;
  };
  double support(const PackedSphere& s, std::uint32_t u) const {
    const Eigen::Vector3d& d = dir_[u];
    return s.x * d.x() + s.y * d.y() + s.z * d.z() + s.r;
  }
  void cap_of(const PackedSphere& s, std::vector<std::uint32_t>& out) const;
  dem::SingleContact contact_of(const PackedSphere& s, std::uint32_t u) const;
  // The owner's single contact sets bins and clearing bound; then the multi-contact criterion
  // over `candidates` (sphere indices; `trial` replaces k's sphere when k is one of them).
  void settle(State& st, std::uint32_t u, std::span<const std::uint32_t> candidates, std::size_t k,
              const PackedSphere* trial) const;
  bool is_deep(const State& st) const { return st.o1 == kNoPatch || st.h1 - st.clear / o_.scale < floor_; }
  int bin(const std::vector<double>& edges, double v) const;
  double goal_of(const std::vector<std::int64_t>& f, const std::vector<std::int64_t>& t, std::int64_t multi) const;

  ContactReference ref_;
  ContactGoalOptions o_;
  dem::ContactBody body_;
  double floor_ = 0, reach_ = 0;  // reach: m, at least every |centre| the bounds allow
  std::uint64_t seed_ = 0;
  DirectionCells dir_;
  std::vector<PackedSphere> sph_;
  std::vector<State> state_;
  std::vector<std::vector<std::uint32_t>> cover_, cap_;
  std::vector<std::int64_t> f_, t_;
  std::int64_t multi_ = 0, deep_ = 0;
  double goal_ = 0;
  // The pending proposal.
  std::size_t trial_k_ = 0;
  PackedSphere trial_sphere_{};
  std::vector<std::uint32_t> trial_cap_, scratch_;
  std::vector<std::pair<std::uint32_t, State>> changes_;
  std::vector<std::int64_t> trial_f_, trial_t_;
  std::int64_t trial_multi_ = 0, trial_deep_ = 0;
  double trial_goal_ = 0;
};

}  // namespace qsphere::optimize
