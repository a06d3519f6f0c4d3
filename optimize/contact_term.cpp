// The contact goal, its reference side and its incremental evaluation. Geometry /R, impacts SI.
// Thread-safety: see the header.
#include "optimize/contact_term.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dem/hertz.hpp"
#include "geometry/base/counter_rng.hpp"
#include "geometry/base/error.hpp"
#include "optimize/contact_statistics.hpp"
#include "optimize/top_two.hpp"

namespace qsphere::optimize {

namespace {

constexpr double kCapMargin = 1e-9;
constexpr double kMaxCapEntries = 2.5e8;  // cap and cover lists, 4 bytes each: 2 GB  // radians: a cap lists every direction the exact test could admit

// W₁ on a grid: Σ_j |C_j − C_ref,j| Δ_j, with C the CDF at each bin's upper edge. `p(j)` gives the
// candidate's bin probabilities.
// With `ks`, the largest |C_j − C_ref,j| too.
template <class P>
double w1(const std::vector<double>& edges, const std::vector<double>& ref, const P& p, double* ks = nullptr) {
  double c = 0, cr = 0, w = 0, d = 0;
  for (std::size_t j = 0; j + 1 < edges.size(); ++j) {
    c += p(j);
    cr += ref[j];
    w += std::abs(c - cr) * (edges[j + 1] - edges[j]);
    d = std::max(d, std::abs(c - cr));
  }
  if (ks) *ks = d;
  return w;
}

ContactStatisticsOptions statistics_options(const ContactGoalOptions& o) {
  ContactStatisticsOptions so;
  so.measure = o.measure;
  return so;
}

std::vector<double> grid(double lo, double hi, int bins) {
  const double pad = 1e-9 * (hi - lo);
  lo -= pad;
  hi += pad;
  std::vector<double> e(std::size_t(bins) + 1);
  for (int j = 0; j <= bins; ++j) e[std::size_t(j)] = lo + (hi - lo) * j / bins;
  return e;
}

// The largest distance from O at which a candidate's or the reference's subsphere centre can be
// in the engine's frame, m: the lever arm bound.
double reach_of(const ContactGoalOptions& o, double r_min) {
  double a = (1 - r_min) * o.scale;
  for (const auto& s : o.engine.spheres) a = std::max(a, s.centre.norm() - o.centre_of_mass.norm());
  return a + o.centre_of_mass.norm();
}

}  // namespace

double contact_goal(const ContactReference& ref, std::span<const double> f_p, std::span<const double> t_p, double multi) {
  double ks = 0;
  const double wf = w1(ref.f_edges, ref.f_p, [&](std::size_t j) { return f_p[j]; }, &ks);
  return wf / ref.f_mean + w1(ref.t_edges, ref.t_p, [&](std::size_t j) { return t_p[j]; }) / ref.t_mean + ks +
         std::abs(multi - ref.multi);
}

double ks_distance(std::span<const double> a, std::span<const double> b) {
  double ca = 0, cb = 0, d = 0;
  for (std::size_t j = 0; j < a.size() && j < b.size(); ++j) {
    ca += a[j];
    cb += b[j];
    d = std::max(d, std::abs(ca - cb));
  }
  return d;
}

dem::ImpactOptions candidate_engine(const ContactGoalOptions& o, const Particle& p) {
  dem::ImpactOptions e = o.engine;
  e.spheres.clear();
  for (const auto& s : p.spheres) e.spheres.push_back({s.centre * o.scale - o.centre_of_mass, s.radius * o.scale});
  return e;
}

ContactReference contact_reference(const SupportRegions& reference, const ContactGoalOptions& o, double r_min, double r_max) {
  require(o.bins >= 2, "ContactGoalOptions", "bins", "at least 2 bins");
  const dem::ContactBody body = dem::contact_body(o.engine);
  // F_max = K^0.4 (5/4 m_eff v0²)^0.6 grows with R_k and m_eff, T_c with m_eff and falls with R_k;
  // m_eff ≥ 1/(1/m + a² tr I⁻¹) for a lever arm |r×d| ≤ a. So the grids' ends are those of the
  // extreme radii and effective masses.
  double r_lo = r_min, r_hi = r_max;
  for (const auto& s : reference.particle.spheres) r_lo = std::min(r_lo, s.radius), r_hi = std::max(r_hi, s.radius);
  const double a = reach_of(o, r_min);
  const double m_lo = 1 / (1 / body.m + a * a * body.inv_I.trace());
  auto single = [&](double m_eff, double radius) {
    const dem::ContactBody b{m_eff, Eigen::Matrix3d::Zero(), body.E_eff, body.v0};
    return dem::single_contact(b, radius * o.scale, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  };
  ContactReference ref;
  ref.f_edges = grid(single(m_lo, r_lo).f_max, single(body.m, r_hi).f_max, o.bins);
  ref.t_edges = grid(single(m_lo, r_hi).t_contact, single(body.m, r_lo).t_contact, o.bins);
  const ContactStatisticsOptions so = statistics_options(o);
  const ContactStatistics cs = contact_statistics(reference, o.engine, so);
  ref.f_mean = cs.f_max_mean;
  ref.t_mean = cs.t_contact_mean;
  ref.multi = cs.multi_contact_probability;
  ref.f_p = contact_distribution(reference, o.engine, ContactQuantity::f_max, ref.f_edges, so);
  ref.t_p = contact_distribution(reference, o.engine, ContactQuantity::t_contact, ref.t_edges, so);
  return ref;
}

ContactHeldOut contact_heldout(const ContactReference& ref, const ContactGoalOptions& o, const Particle& candidate) {
  const SupportRegions regions = support_regions(candidate);
  const dem::ImpactOptions engine = candidate_engine(o, candidate);
  const ContactStatisticsOptions so = statistics_options(o);
  const ContactStatistics cs = contact_statistics(regions, engine, so);
  const std::vector<double> f = contact_distribution(regions, engine, ContactQuantity::f_max, ref.f_edges, so);
  const std::vector<double> t = contact_distribution(regions, engine, ContactQuantity::t_contact, ref.t_edges, so);
  ContactHeldOut h;
  h.goal = contact_goal(ref, f, t, cs.multi_contact_probability);
  h.f_mean = cs.f_max_mean;
  h.t_mean = cs.t_contact_mean;
  h.multi = cs.multi_contact_probability;
  h.f_mean_rel = h.f_mean / ref.f_mean - 1;
  h.t_mean_rel = h.t_mean / ref.t_mean - 1;
  h.ks_f = ks_distance(f, ref.f_p);
  h.ks_t = ks_distance(t, ref.t_p);
  return h;
}

ContactTerm::ContactTerm(const ContactReference& ref, const ContactGoalOptions& o, double r_min, std::uint64_t seed)
    : ref_(ref), o_(o), body_(dem::contact_body(o.engine)), seed_(seed) {
  require(o.directions >= 1000, "ContactGoalOptions", "directions", "at least 1000 training directions");
  // Every candidate's centre lies within 1 − r_min of O: the lever arms' bound of the clearing
  // bound (a larger one only clears fewer subspheres at once; the criterion is the same).
  reach_ = reach_of(o, r_min);
  // The clearing bound's largest value: the deepest overlap (m_eff = m, the smallest stiffness)
  // and the largest turn coefficient, |β| ≤ m λ_max(I⁻¹) reach · 2 reach. The bound sets the
  // caps' floor, so it is kept tight: with the trace instead of λ_max the caps of the paper's
  // scene were near hemispheres.
  const dem::ContactBody b{body_.m, Eigen::Matrix3d::Zero(), body_.E_eff, body_.v0};
  const double delta = dem::single_contact(b, r_min * o.scale, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).delta_max;
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(body_.inv_I, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  const double beta = body_.m * std::max(0.0, lambda) * reach_ * 2 * reach_;
  const double clear = delta * (1 + beta * (1 + dem::hertz_duration_factor())) / o.scale;
  // A feasible particle has no dent deeper than r_min on the depth rays, so h ≥ ρ ≥ 1 − r_min
  // there; another r_min covers the dents between them.
  floor_ = 1 - 2 * r_min - clear;
}

int ContactTerm::bin(const std::vector<double>& e, double v) const {
  const int B = int(e.size()) - 1;
  return std::clamp(int((v - e.front()) / (e.back() - e.front()) * B), 0, B - 1);
}

dem::SingleContact ContactTerm::contact_of(const PackedSphere& s, std::uint32_t u) const {
  return dem::single_contact(body_, s.r * o_.scale, Eigen::Vector3d(s.x, s.y, s.z) * o_.scale - o_.centre_of_mass, dir_[u]);
}

void ContactTerm::cap_of(const PackedSphere& s, std::vector<std::uint32_t>& out) const {
  out.clear();
  const Eigen::Vector3d X(s.x, s.y, s.z);
  const double a = X.norm();
  if (!(a > 0)) {  // h_k = R_k in every direction
    if (s.r >= floor_) dir_.cap(Eigen::Vector3d::UnitZ(), 4.0, out);
    return;
  }
  const double c = (floor_ - s.r) / a;
  if (c > 1) return;
  dir_.cap(X / a, std::acos(std::max(c, -1.0)) + kCapMargin, out);
}

void ContactTerm::settle(State& st, std::uint32_t u, std::span<const std::uint32_t> cand, std::size_t k,
                         const PackedSphere* trial) const {
  st.multi = false;
  st.fb = st.tb = 0;
  st.clear = 0;
  if (st.o1 == kNoPatch) return;
  auto sphere = [&](std::uint32_t j) -> const PackedSphere& { return trial && j == k ? *trial : sph_[j]; };
  const Eigen::Vector3d& d = dir_[u];
  const dem::SingleContact c = contact_of(sphere(st.o1), u);
  st.fb = bin(ref_.f_edges, c.f_max);
  st.tb = bin(ref_.t_edges, c.t_contact);
  // The clearing bound of dem::second_contact_predicted, m: no subsphere farther than this from
  // the wall can reach it during the owner's contact.
  const PackedSphere& so = sphere(st.o1);
  const Eigen::Vector3d r_k = Eigen::Vector3d(so.x, so.y, so.z) * o_.scale - o_.centre_of_mass;
  static const double duration = dem::hertz_duration_factor();
  const double beta_max = c.m_eff * (body_.inv_I * r_k.cross(d)).norm() * 2 * reach_;
  st.clear = c.delta_max * (1 + beta_max * (1 + duration));
  if ((st.h1 - st.h2) * o_.scale >= st.clear) return;  // every other subsphere is cleared
  std::uint32_t first = 0;
  while (cand[first] != st.o1) ++first;
  st.multi = dem::second_contact_predicted(
      body_, c, first, std::uint32_t(cand.size()),
      [&](std::uint32_t i) {
        const PackedSphere& s = sphere(cand[i]);
        return Eigen::Vector3d(Eigen::Vector3d(s.x, s.y, s.z) * o_.scale - o_.centre_of_mass);
      },
      [&](std::uint32_t i) { return (st.h1 - support(sphere(cand[i]), u)) * o_.scale; }, d, reach_);
}

void ContactTerm::rebuild(std::span<const PackedSphere> s, std::uint64_t epoch) {
  // The lattice, turned by a random rotation per epoch (counter RNG: seed, epoch): any rotation
  // keeps the solid-angle measure, only one about z keeps the paper's angles.
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  if (epoch > 0) {
    const std::uint64_t stream = seed_ ^ 0xc0a7ac7ULL;
    if (o_.measure == Measure::PaperAngles) {
      rot = Eigen::AngleAxisd(2 * std::numbers::pi * counter_uniform(stream, epoch, 0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    } else {
      double q[4], n2 = 0;
      for (std::uint64_t attempt = 0;; ++attempt) {
        n2 = 0;
        for (int i = 0; i < 4; ++i) {
          q[i] = 2 * counter_uniform(stream, epoch, 4 * attempt + std::uint64_t(i)) - 1;
          n2 += q[i] * q[i];
        }
        if (n2 <= 1 && n2 > 1e-6) break;
      }
      rot = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    }
  }
  const DirectionSampler sampler{o_.directions, o_.measure, false, 0};
  std::vector<Eigen::Vector3d> d(o_.directions);
  for (std::uint64_t i = 0; i < o_.directions; ++i) d[i] = rot * sampler(i);
  dir_.assign(std::move(d));

  sph_.assign(s.begin(), s.end());
  const std::size_t M = dir_.size(), B = ref_.f_edges.size() - 1;
  // Bounded memory: every cap is listed twice (by subsphere and by direction), 8 bytes per entry.
  // Estimated from the caps' solid angles before anything is allocated.
  double entries = 0;
  for (const auto& sp : sph_) {
    const double a = std::sqrt(sp.x * sp.x + sp.y * sp.y + sp.z * sp.z);
    const double c = a > 0 ? std::clamp((floor_ - sp.r) / a, -1.0, 1.0) : (sp.r >= floor_ ? -1.0 : 1.0);
    entries += 0.5 * (1 - c) * double(M);
  }
  require(entries <= kMaxCapEntries, "ContactGoalOptions", "directions",
          "the caps of " + std::to_string(sph_.size()) + " subspheres over " + std::to_string(M) + " directions hold ~" +
              std::to_string(std::llround(entries / 1e6)) + "e6 entries, more than the " +
              std::to_string(std::llround(kMaxCapEntries / 1e6)) + "e6 (2 GB) allowed: use fewer contact directions");
  cap_.assign(sph_.size(), {});
  cover_.assign(M, {});
  for (std::uint32_t k = 0; k < sph_.size(); ++k) {
    cap_of(sph_[k], cap_[k]);
    for (auto u : cap_[k]) cover_[u].push_back(k);
  }
  state_.assign(M, State{});
  f_.assign(B, 0);
  t_.assign(ref_.t_edges.size() - 1, 0);
  multi_ = deep_ = 0;
  for (std::uint32_t u = 0; u < M; ++u) {
    State& st = state_[u];
    for (auto j : cover_[u]) {
      offer_top_two(support(sph_[j], u), j, st.h1, st.o1, st.h2, st.o2);
    }
    settle(st, u, cover_[u], sph_.size(), nullptr);
    if (is_deep(st)) {
      ++deep_;
      continue;
    }
    ++f_[st.fb];
    ++t_[st.tb];
    multi_ += st.multi;
  }
  goal_ = goal_of(f_, t_, multi_);
}

double ContactTerm::goal_of(const std::vector<std::int64_t>& f, const std::vector<std::int64_t>& t, std::int64_t multi) const {
  const double M = double(dir_.size());
  double ks = 0;
  const double wf = w1(ref_.f_edges, ref_.f_p, [&](std::size_t j) { return double(f[j]) / M; }, &ks);
  return wf / ref_.f_mean + w1(ref_.t_edges, ref_.t_p, [&](std::size_t j) { return double(t[j]) / M; }) / ref_.t_mean + ks +
         std::abs(double(multi) / M - ref_.multi);
}

std::optional<double> ContactTerm::propose(std::size_t k, const PackedSphere& trial) {
  trial_k_ = k;
  trial_sphere_ = trial;
  cap_of(trial, trial_cap_);
  changes_.clear();
  trial_f_ = f_;
  trial_t_ = t_;
  trial_multi_ = multi_;
  trial_deep_ = deep_;
  const PackedSphere& old = sph_[k];
  const auto kk = std::uint32_t(k);
  constexpr double none = -std::numeric_limits<double>::infinity();
  auto visit = [&](std::uint32_t u, bool in_old, bool in_new) {
    const State before = state_[u];
    State st = before;
    const double hk_old = in_old ? support(old, u) : none, hk_new = in_new ? support(trial, u) : none;
    const auto others = [&](auto offer) {
      for (auto j : cover_[u])
        if (j != kk) offer(support(sph_[j], u), j);
    };
    const bool top = update_top_two(hk_new, kk, st.h1, st.o1, st.h2, st.o2, -1.0, kNoPatch, others);
    // k within the owner's clearing bound, before or after: the criterion may change.
    const bool near_old = in_old && before.o1 != kk && before.o1 != kNoPatch && (before.h1 - hk_old) * o_.scale < before.clear;
    const bool near_new = in_new && st.o1 != kk && st.o1 != kNoPatch && st.o1 == before.o1 &&
                          (st.h1 - hk_new) * o_.scale < before.clear;
    if (!top && !near_old && !near_new) return;
    scratch_.clear();
    for (auto j : cover_[u])
      if (j != kk) scratch_.push_back(j);
    if (in_new) scratch_.push_back(kk);
    settle(st, u, scratch_, k, &trial);
    if (is_deep(before)) {
      --trial_deep_;
    } else {
      --trial_f_[before.fb];
      --trial_t_[before.tb];
      trial_multi_ -= before.multi;
    }
    if (is_deep(st)) {
      ++trial_deep_;
    } else {
      ++trial_f_[st.fb];
      ++trial_t_[st.tb];
      trial_multi_ += st.multi;
    }
    changes_.emplace_back(u, st);
  };
  // Both cap lists are sorted: visit their union once each, in index order.
  const auto& a = cap_[k];
  const auto& b = trial_cap_;
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i] < b[j])) visit(a[i++], true, false);
    else if (i == a.size() || b[j] < a[i]) visit(b[j++], false, true);
    else visit(a[i++], true, true), ++j;
  }
  if (trial_deep_ > 0) return std::nullopt;
  trial_goal_ = goal_of(trial_f_, trial_t_, trial_multi_);
  return trial_goal_;
}

void ContactTerm::accept() {
  const std::size_t k = trial_k_;
  for (const auto& [u, st] : changes_) state_[u] = st;
  for (auto u : cap_[k]) {
    auto& cv = cover_[u];
    cv.erase(std::find(cv.begin(), cv.end(), std::uint32_t(k)));
  }
  for (auto u : trial_cap_) cover_[u].push_back(std::uint32_t(k));
  std::swap(cap_[k], trial_cap_);
  sph_[k] = trial_sphere_;
  f_ = trial_f_;
  t_ = trial_t_;
  multi_ = trial_multi_;
  deep_ = trial_deep_;
  goal_ = trial_goal_;
}

ContactTerm::Tally ContactTerm::full_tally() const {
  Tally out{std::vector<std::int64_t>(f_.size(), 0), std::vector<std::int64_t>(t_.size(), 0), 0, 0};
  std::vector<std::uint32_t> all(sph_.size());
  for (std::uint32_t j = 0; j < all.size(); ++j) all[j] = j;
  for (std::uint32_t u = 0; u < dir_.size(); ++u) {
    State st;
    for (auto j : all) {
      offer_top_two(support(sph_[j], u), j, st.h1, st.o1, st.h2, st.o2);
    }
    if (st.h1 < floor_) st.o1 = kNoPatch;  // as the caps see it: nothing reaches the floor
    settle(st, u, all, all.size(), nullptr);
    if (is_deep(st)) {
      ++out.deep;
      continue;
    }
    ++out.f[st.fb];
    ++out.t[st.tb];
    out.multi += st.multi;
  }
  return out;
}

}  // namespace qsphere::optimize
