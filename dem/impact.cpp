// The impact loop, specialised at compile time over the effect set (damping, friction, gravity,
// rotation) and dispatched once per engine. SI units, world frame (wall z = 0, normal +z).
// Thread-safety: the engine is read-only during run(); all mutable state is in the Workspace.
#include "dem/impact.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dem/coulomb_friction.hpp"
#include "dem/hertz.hpp"
#include "dem/hertz_endpoint.hpp"
#include "dem/single_contact.hpp"
#include "dem/viscoelastic.hpp"
#include "geometry/base/error.hpp"

namespace qsphere::dem {

struct ImpactEngine::Setup {
  std::size_t n = 0;
  std::vector<Eigen::Vector3d> body;  // subsphere centres, body frame
  std::vector<double> r, K, eta, shear;  // radius, Hertz K, Tsuji η, mindlin_factor (k_t = shear·√δ)
  std::vector<double> dist;              // |centre|
  double m = 0, inv_m = 0, I_iso = 0, inv_I_iso = 0, I_min = 0, mu = 0, v0 = 0;
  Eigen::Vector2d vt = Eigen::Vector2d::Zero();
  Eigen::Matrix3d inv_I_body = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double dt = 0, max_time = 0, skin = 0, reach = 0;  // reach: largest |centre| of a subsphere
  bool brute_force = false, endpoint = true;
  ContactBody contact;  // for the single-contact prediction
  ImpactResult (*loop)(const Setup&, const Eigen::Quaterniond&, Workspace&) = nullptr;
};

namespace {

using Eigen::Vector3d;
using Eigen::Quaterniond;

constexpr std::uint8_t kTouching = 1, kTouched = 2, kListed = 4;

// The rotation by the vector θ (angle |θ|, axis θ/|θ|) as a unit quaternion. A step turns by
// |ω|·dt ≪ 1, where the series of cos(a/2) and sin(a/2)/a to a⁶ are exact in double (next terms
// < 1e-17 for a < 1e-2) and save the libm call that otherwise dominates a step.
Quaterniond exp_map(const Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 < 1e-4) {
    const double c = 1 - a2 / 8 * (1 - a2 / 48 * (1 - a2 / 120));
    const double sa = 0.5 * (1 - a2 / 24 * (1 - a2 / 80 * (1 - a2 / 168)));
    return Quaterniond(c, sa * theta.x(), sa * theta.y(), sa * theta.z());
  }
  const double a = std::sqrt(a2);
  return Quaterniond(Eigen::AngleAxisd(a, theta / a));
}

// True if a subsphere may still reach the wall, from bounds: gap (m) now, the fastest its height
// can fall through rotation (`rate`, m/s) and by how much at most (`drop`, m), the centre rising
// at `vz` (m/s). The lowest the gap can get is min over t of gap + vz t − min(rate t, drop).
bool may_return(double gap, double vz, double rate, double drop) {
  if (!(gap > 0)) return true;
  if (vz >= rate) return false;
  return gap + vz * drop / rate - drop <= 0;
}

// The same, exactly, for a centre circling a fixed axis at constant ω: its height above the
// wall is g(t) = gap + vz t + A (cos(Ωt + φ) − cos φ). Each later local minimum is higher than the
// one before by vz·2π/Ω, so only the first one (sin(Ωt + φ) = vz/(AΩ), cos < 0) needs checking.
// Needs vz > 0.
// Kept out of line: it runs once or twice per impact, and inlined it crowds the step loop.
[[gnu::noinline]] bool orbit_may_return(double gap, double vz, const Vector3d& o, const Vector3d& omega) {
  if (!(gap > 0)) return true;
  const double W = omega.norm();
  if (W == 0) return false;
  const Vector3d axis = omega / W, p = o - o.dot(axis) * axis;
  const double A = p.norm() * std::sqrt(std::max(0.0, 1 - axis.z() * axis.z()));
  if (A * W <= vz) return false;  // g(t) never decreases
  if (!may_return(gap, vz, A * W, 2 * A)) return false;  // cleared by the bound, without trigonometry
  const double c = p.z() / A, sn = -omega.cross(p).z() / (W * A);  // cos φ, sin φ
  const double phi = std::atan2(sn, c);
  double theta = std::numbers::pi - std::asin(vz / (A * W));
  while (theta < phi) theta += 2 * std::numbers::pi;
  while (theta - 2 * std::numbers::pi >= phi) theta -= 2 * std::numbers::pi;
  const double t = (theta - phi) / W;
  return gap + vz * t + A * (std::cos(theta) - c) <= 0;
}

// Out of line: it runs at a contact's two ends only, and inlined it crowds the step loop.
[[gnu::noinline]] double endpoint_impulse(double K, double rate, double frac, double dt) {
  return hertz_endpoint_impulse(K, rate, frac, dt);
}

// The impact's state between steps, world frame, SI, in small parts (each one the compiler keeps
// in registers; a single struct of all of it would live in memory): the body's motion, its
// orientation, and the forces of the last contact stage with their dissipative parts.
struct Motion {
  Vector3d x, v, L = Vector3d::Zero(), omega = Vector3d::Zero();  // centre, velocity, angular momentum and velocity
};
struct Pose {
  Quaterniond q;  // world_from_body
  Eigen::Matrix3d R;
};
struct Loads {
  Vector3d F = Vector3d::Zero(), T = Vector3d::Zero(), F_diss = Vector3d::Zero(), T_diss = Vector3d::Zero();
};

// The half-kicked velocities of a step: v and L at t + dt/2, ω from them (w; w_start at the
// orientation before the drift), and a bound on |ω| for the candidate refresh.
struct HalfStep {
  Vector3d v, L, w = Vector3d::Zero(), w_start;
  double spin_bound = 0;
};

// Endpoint corrections of a step: normal impulse (N·s) and its moment o × (0, 0, J).
struct EndImpulse {
  double J = 0, Tx = 0, Ty = 0;
  // One contact end inside the step, the gap `inside` (< 0) and `outside` (≥ 0) at its two ends:
  // δ changes at rate (outside − inside)/dt and the sample inside lies −inside/(outside − inside)
  // steps from the end.
  void add(double K, double inside, double outside, double dt, const Vector3d& o) {
    const double Jk = -endpoint_impulse(K, (outside - inside) / dt, -inside / (outside - inside), dt);
    J += Jk;
    Tx += o.y() * Jk;
    Ty -= o.x() * Jk;
  }
};

// What the contact stage of a step found.
struct ContactSum {
  double Fn_total = 0, first_onset = 0, final_off = 0;
  int count = 0;
  EndImpulse end;
};

template <Rotation kRot>
inline Vector3d world_omega(const ImpactEngine::Setup& s, const Eigen::Matrix3d& Rm, const Vector3d& Lw) {
  if constexpr (kRot == Rotation::isotropic) return Lw * s.inv_I_iso;
  else return Rm * (s.inv_I_body * (Rm.transpose() * Lw));
}

// Candidates: the subspheres within `skin` of the wall. A subsphere not listed was farther than
// skin when the list was built and has since come closer by at most `moved`, so the list is
// rebuilt before moved could reach skin: no contact is ever missed.
template <bool kSpin>
inline void refresh_candidates(const ImpactEngine::Setup& s, const Vector3d& x, const Eigen::Matrix3d& R,
                               ImpactEngine::Workspace& w, bool fresh) {
  w.candidates.clear();
  for (std::size_t k = 0; k < s.n; ++k) {
    if (!fresh && kSpin) w.offset[k] = R * s.body[k];
    const double gap = x.z() + (w.offset[k].z() - s.r[k]);
    w.gap[k] = gap;  // for the unlisted: a lower bound is gap − moved later on
    if (gap <= s.skin || (w.state[k] & kTouching) || s.brute_force) {
      w.candidates.push_back(std::uint32_t(k));
      w.state[k] |= kListed;
    } else {
      w.state[k] &= std::uint8_t(~kListed);
    }
  }
}

// First half kick: v and L to t + dt/2; books the first half of the dissipative work.
template <bool kDissipative, Rotation kRot>
inline HalfStep half_kick(const ImpactEngine::Setup& s, const Motion& m, const Pose& p, const Loads& f, double& W_diss,
                          double h) {
  constexpr bool kSpin = kRot != Rotation::none;
  HalfStep hs;
  hs.v = m.v + (f.F * s.inv_m) * h;
  hs.L = m.L;
  if constexpr (kSpin) hs.L = m.L + f.T * h;
  if constexpr (kRot == Rotation::isotropic) {
    hs.w = hs.L * s.inv_I_iso;
    // |ω|₁ ≥ |ω|₂: a bound without a square root on the step's critical path.
    hs.spin_bound = std::abs(hs.w.x()) + std::abs(hs.w.y()) + std::abs(hs.w.z());
  } else if constexpr (kRot == Rotation::full) {
    hs.spin_bound = hs.L.norm() / s.I_min;
  }
  // ω from the half-kicked L at the orientation before the drift.
  hs.w_start = hs.w;
  if constexpr (kRot == Rotation::full) hs.w_start = world_omega<kRot>(s, p.R, hs.L);
  if constexpr (kDissipative) {
    W_diss += f.F_diss.dot(m.v + hs.v) * (0.5 * h);
    if constexpr (kSpin) W_diss += f.T_diss.dot(m.omega + hs.w_start) * (0.5 * h);
  }
  return hs;
}

// Drift: the centre by v dt, the orientation by the exponential map of ω dt.
template <Rotation kRot>
inline void drift(const ImpactEngine::Setup& s, Motion& m, Pose& p, HalfStep& hs, double dt, double h) {
  m.x += hs.v * dt;
  if constexpr (kRot != Rotation::none) {
    if constexpr (kRot == Rotation::full) {
      // Implicit-midpoint-like update: ω at the half-rotated orientation (second order).
      const Eigen::Matrix3d R_mid = (exp_map(hs.w_start * h) * p.q).toRotationMatrix();
      hs.w = world_omega<kRot>(s, R_mid, hs.L);
    }
    // The product of unit quaternions drifts from unit length by rounding only; one Newton step
    // q·(3 − |q|²)/2 restores it to O(ε²) without a square root or division.
    p.q = exp_map(hs.w * dt) * p.q;
    p.q.coeffs() *= 0.5 * (3 - p.q.squaredNorm());
    p.R = p.q.toRotationMatrix();
  }
}

// Contacts at the new positions (time t + dt): Hertz for every listed subsphere below the wall,
// damping and friction if asked for, onset and separation located inside the step and corrected
// at its ends. Velocity-dependent parts use the half-step velocity; the damping force at t + dt
// needs the velocity there, which the second kick has not made yet: predicted with the previous
// forces (error O(dt²); the half-step velocity would lag by O(dt) and shift the restitution by
// ~1e-4). Replaces the loads.
template <bool kDamp, bool kFric, Rotation kRot>
inline ContactSum contacts(const ImpactEngine::Setup& s, const Vector3d& x, const Eigen::Matrix3d& R, Loads& f,
                           const HalfStep& hs, ImpactEngine::Workspace& w, ImpactResult& res, double t, double dt,
                           double h) {
  constexpr bool kSpin = kRot != Rotation::none;
  Vector3d v_pred = hs.v, w_pred = hs.w;
  if constexpr (kDamp) {
    v_pred = hs.v + (f.F * s.inv_m) * h;
    if constexpr (kSpin) w_pred = world_omega<kRot>(s, R, hs.L + f.T * h);
  }
  f.F.setZero();
  f.T.setZero();
  if constexpr (kDamp || kFric) {
    f.F_diss.setZero();
    f.T_diss.setZero();
  }
  // Accumulated in locals and returned at the end: kept in registers through the loop.
  double Fn_total = 0, first_onset = t + dt, final_off = t;
  int count = 0;
  EndImpulse end;
  for (const std::uint32_t k : w.candidates) {
    if constexpr (kSpin) w.offset[k] = R * s.body[k];
    const Vector3d& o = w.offset[k];
    const double gap = x.z() + (o.z() - s.r[k]), gap_old = w.gap[k];
    w.gap[k] = gap;
    std::uint8_t& st = w.state[k];
    if (gap < 0) {
      if (!(st & kTouching)) {  // onset inside the step, by linear interpolation of the gap
        first_onset = std::min(first_onset, t + dt * gap_old / (gap_old - gap));
        if (s.endpoint) end.add(s.K[k], gap, gap_old, dt, o);
        if (!(st & kTouched)) ++res.contacts_distinct;
        st = kTouching | kTouched;
      }
      ++count;
      const double delta = -gap;
      double Fn = hertz_force(s.K[k], delta);
      Vector3d Fk(0, 0, 0);
      if constexpr (kDamp) {
        const double rate = -(v_pred.z() + w_pred.cross(o).z());  // dδ/dt at t + dt
        const double Fd = tsuji_damping_force(s.eta[k], delta, rate);
        Fn += Fd;
        f.F_diss.z() += Fd;
        if constexpr (kSpin) f.T_diss += o.cross(Vector3d(0, 0, Fd));
      }
      Fk.z() = Fn;
      Fn_total += Fn;
      if constexpr (kFric) {
        const Vector3d arm = o - Vector3d(0, 0, s.r[k] - 0.5 * delta);
        const Vector3d vc = hs.v + hs.w.cross(arm);
        bool sliding = false;
        const double kt = s.shear[k] * std::sqrt(delta);
        const Eigen::Vector2d Ft =
            coulomb_force(kt, w.kt[k], s.mu, Fn, Eigen::Vector2d(vc.x(), vc.y()) * dt, w.ft[k], sliding);
        w.kt[k] = kt;
        Fk.x() = Ft.x();
        Fk.y() = Ft.y();
        const Vector3d Tt = arm.cross(Vector3d(Ft.x(), Ft.y(), 0));
        f.F_diss += Vector3d(Ft.x(), Ft.y(), 0);
        f.T_diss += Tt;
        f.T += Tt;
      }
      f.F += Fk;
      if constexpr (kSpin) f.T += o.cross(Vector3d(0, 0, Fn));
    } else if (st & kTouching) {  // separation inside the step
      final_off = std::max(final_off, t + dt * (-gap_old) / (gap - gap_old));
      if (s.endpoint) end.add(s.K[k], gap_old, gap, dt, o);
      st &= std::uint8_t(~kTouching);
      if constexpr (kFric) {
        w.ft[k].setZero();
        w.kt[k] = 0;
      }
    }
  }
  return ContactSum{Fn_total, first_onset, final_off, count, end};
}

// Second half kick: v and L to t + dt with the new loads and the endpoint impulse; books the
// second half of the dissipative work.
template <bool kDissipative, Rotation kRot>
inline void second_kick(const ImpactEngine::Setup& s, Motion& m, const Eigen::Matrix3d& R, const Loads& f,
                        const HalfStep& hs, const EndImpulse& end, double& W_diss, double h) {
  m.v = hs.v + (f.F * s.inv_m) * h;
  m.v.z() += end.J * s.inv_m;
  if constexpr (kRot != Rotation::none) {
    m.L = hs.L + f.T * h + Vector3d(end.Tx, end.Ty, 0);
    const Vector3d w_end = world_omega<kRot>(s, R, m.L);
    if constexpr (kDissipative) W_diss += f.T_diss.dot(world_omega<kRot>(s, R, hs.L) + w_end) * (0.5 * h);
    m.omega = w_end;
  }
  if constexpr (kDissipative) W_diss += f.F_diss.dot(hs.v + m.v) * (0.5 * h);
}

// The single-contact prediction of this orientation: the first subsphere, its elastic impact, and
// whether another subsphere reaches the wall during it (dem::second_contact_predicted); every
// subsphere's gap is known from the placement.
inline void predict_single_contact(const ImpactEngine::Setup& s, const Eigen::Matrix3d& R, std::uint32_t first,
                                   const ImpactEngine::Workspace& w, ImpactResult& res) {
  const Vector3d d = -R.row(2).transpose();  // the body direction facing the wall
  const SingleContact c = single_contact(s.contact, s.r[first], s.body[first], d);
  res.first_subsphere = first;
  res.f_max_single = c.f_max;
  res.t_contact_single = c.t_contact;
  res.multi_contact_predicted = second_contact_predicted(
      s.contact, c, first, s.n, [&](std::uint32_t j) -> const Vector3d& { return s.body[j]; },
      [&](std::uint32_t j) { return w.gap[j]; }, d, s.reach);
}

// The end test, once in free flight after a contact and rising: whether any subsphere can come
// back to the wall (for gravity: before the centre's apex, where the rise v_z t − g t²/2 is at
// least v_z t / 2). `moved` bounds how far the unlisted came since the candidates were built.
template <bool kGrav, Rotation kRot>
inline bool may_touch_again(const ImpactEngine::Setup& s, const Motion& m, const Eigen::Matrix3d& R,
                            const ImpactEngine::Workspace& w, double moved) {
  constexpr bool kSpin = kRot != Rotation::none;
  const double vz = kGrav ? 0.5 * m.v.z() : m.v.z();
  bool again = false;
  if constexpr (kRot == Rotation::full) {
    // Torque-free: L is fixed and ω·L = 2E_rot, so ω = Ω_L L̂ + ω⊥ with Ω_L = 2E_rot/|L|
    // constant and |ω⊥|² ≤ ω_b² − Ω_L², ω_b = min(|L|, √(2 E_rot I_min))/I_min. In the frame
    // turning about L̂ at Ω_L a point drifts at most |ω⊥||X_k| per unit time, so its height is
    // at least the constant-ω orbit's with the rise vz reduced by that drift.
    const double Ln = m.L.norm(), E_rot = 0.5 * m.omega.dot(m.L);
    const double w_b = Ln > 0 ? std::min(Ln, std::sqrt(2 * E_rot * s.I_min)) / s.I_min : 0.0;
    const double Om = Ln > 0 ? 2 * E_rot / Ln : 0.0, w_perp = std::sqrt(std::max(0.0, w_b * w_b - Om * Om));
    const Vector3d spin = Ln > 0 ? Vector3d(Om * m.L / Ln) : Vector3d::Zero();
    for (std::size_t k = 0; k < s.n && !again; ++k) {
      if (!(w.state[k] & kListed) && !may_return(w.gap[k] - moved, vz, w_b * s.dist[k], 2 * s.dist[k])) continue;
      const Vector3d o = R * s.body[k];
      const double gap = m.x.z() + (o.z() - s.r[k]), vz_k = vz - w_perp * s.dist[k];
      again = vz_k > 0 ? orbit_may_return(gap, vz_k, o, spin) : may_return(gap, vz, w_b * s.dist[k], o.z() + s.dist[k]);
    }
  } else {
    // Constant ω (or none) in free flight: every centre circles the axis; checked exactly for all
    // subspheres, listed or not.
    const double wn = m.omega.norm();
    for (std::size_t k = 0; k < s.n && !again; ++k) {
      // An unlisted subsphere is cleared first by a bound (gap ≥ gap at the rebuild − moved,
      // speed ≤ |ω| |X_k|, drop ≤ 2|X_k|), without rotating it.
      if (!(w.state[k] & kListed) && !may_return(w.gap[k] - moved, vz, wn * s.dist[k], 2 * s.dist[k])) continue;
      const Vector3d o = kSpin ? Vector3d(R * s.body[k]) : w.offset[k];
      again = orbit_may_return(m.x.z() + (o.z() - s.r[k]), vz, o, m.omega);
    }
  }
  return again;
}

template <bool kDamp, bool kFric, bool kGrav, Rotation kRot>
// flatten: the step loop inlines its stages and their small Eigen and quaternion helpers (GCC
// stops doing so on its own once the file has many instantiations, which cost 20 %).
[[gnu::flatten]] ImpactResult impact_loop(const ImpactEngine::Setup& s, const Quaterniond& q0, ImpactEngine::Workspace& w) {
  constexpr bool kSpin = kRot != Rotation::none, kDissipative = kDamp || kFric;
  const double dt = s.dt, h = 0.5 * dt;
  Pose p;
  p.q = q0.normalized();
  p.R = p.q.toRotationMatrix();
  w.gap.resize(s.n);
  w.offset.resize(s.n);
  w.state.assign(s.n, 0);
  if constexpr (kFric) {
    w.ft.assign(s.n, Eigen::Vector2d::Zero());
    w.kt.assign(s.n, 0.0);
  }
  // Analytic first contact: the lowest point on the wall at t = 0 (the first index of a tie).
  double low = std::numeric_limits<double>::infinity();
  std::uint32_t first = 0;
  for (std::size_t k = 0; k < s.n; ++k) {
    w.offset[k] = p.R * s.body[k];
    const double z = w.offset[k].z() - s.r[k];
    if (z < low) {
      low = z;
      first = std::uint32_t(k);
    }
  }
  Motion m;
  m.x = Vector3d(0, 0, -low);
  m.v = Vector3d(s.vt.x(), s.vt.y(), -s.v0);
  refresh_candidates<kSpin>(s, m.x, p.R, w, true);
  ImpactResult res;
  predict_single_contact(s, p.R, first, w, res);
  double moved = 0;  // motion bound since the candidates were built
  const double E0 = 0.5 * s.m * m.v.squaredNorm() - (kGrav ? s.m * s.g.dot(m.x) : 0.0);
  // Work of damping and tangential forces, booked per half-kick as the integrator applies them,
  // so energy_error measures the conservative (Hertz) integration error alone. (The endpoint
  // impulse joins the second half-kick's velocity, shifting the booked work by O(F_d J dt / m).)
  double W_diss = 0;
  Loads f;
  if constexpr (kGrav) f.F = s.m * s.g;

  double t = 0, phase_start = 0, last_separation = 0;
  int in_contact = 0;
  const auto max_steps = std::uint64_t(std::ceil(s.max_time / dt));
  std::uint64_t step = 0;
  for (; step < max_steps; ++step) {
    HalfStep hs = half_kick<kDissipative, kRot>(s, m, p, f, W_diss, h);
    // (The skin is at least 4 steps of the fastest possible motion, so one rebuild suffices.)
    const double step_motion = (std::abs(hs.v.z()) + hs.spin_bound * s.reach) * dt;
    if (moved + step_motion >= s.skin && !s.brute_force) {
      refresh_candidates<kSpin>(s, m.x, p.R, w, false);
      moved = 0;
    }
    drift<kRot>(s, m, p, hs, dt, h);
    moved += step_motion;
    const ContactSum c = contacts<kDamp, kFric, kRot>(s, m.x, p.R, f, hs, w, res, t, dt, h);
    if constexpr (kGrav) f.F += s.m * s.g;
    second_kick<kDissipative, kRot>(s, m, p.R, f, hs, c.end, W_diss, h);
    t += dt;

    // Statistics. The force exists at the steps: its largest sample, as LAMMPS, LIGGGHTS and
    // Yade report it.
    res.contacts_max = std::max(res.contacts_max, c.count);
    if (in_contact == 0 && c.count > 0) {
      phase_start = c.first_onset;
      ++res.contact_phases;
    } else if (in_contact > 0 && c.count == 0) {
      res.t_in_contact += c.final_off - phase_start;
      last_separation = c.final_off;
    }
    in_contact = c.count;
    res.f_max = std::max(res.f_max, c.Fn_total);
    if (c.count == 0 && res.contact_phases > 0 && m.v.z() > 0 && !s.brute_force &&
        !may_touch_again<kGrav, kRot>(s, m, p.R, w, moved))
      break;
  }
  // The loop breaks inside step `step` (which then counts) or runs out after max_steps.
  const bool ended_early = step < max_steps;
  res.complete = ended_early || (s.brute_force && in_contact == 0);
  res.steps = step + (ended_early ? 1 : 0);
  res.t_contact = last_separation;
  res.v = m.v;
  res.w = m.omega;
  res.restitution = m.v.z() / s.v0;
  const double E_trans = 0.5 * s.m * m.v.squaredNorm(), E_rot = kSpin ? 0.5 * m.omega.dot(m.L) : 0.0;
  res.rotational_energy_fraction = E_rot / (E_trans + E_rot);
  double E_el = 0;
  for (const std::uint32_t k : w.candidates) E_el += hertz_energy(s.K[k], -w.gap[k]);
  const double E1 = E_trans + E_rot + E_el - (kGrav ? s.m * s.g.dot(m.x) : 0.0);
  res.energy_error = (E1 - E0 - W_diss) / E0;
  return res;
}

using Loop = ImpactResult (*)(const ImpactEngine::Setup&, const Quaterniond&, ImpactEngine::Workspace&);

template <bool D, bool F, bool G>
Loop pick_rotation(Rotation r) {
  switch (r) {
    case Rotation::none: return &impact_loop<D, F, G, Rotation::none>;
    case Rotation::isotropic: return &impact_loop<D, F, G, Rotation::isotropic>;
    case Rotation::full: return &impact_loop<D, F, G, Rotation::full>;
  }
  return nullptr;
}

template <bool D, bool F>
Loop pick_gravity(bool g, Rotation r) {
  return g ? pick_rotation<D, F, true>(r) : pick_rotation<D, F, false>(r);
}

template <bool D>
Loop pick_friction(bool f, bool g, Rotation r) {
  return f ? pick_gravity<D, true>(g, r) : pick_gravity<D, false>(g, r);
}

Loop pick_loop(const EffectOptions& e) {
  const bool d = e.damping == Damping::viscoelastic, f = e.tangential == Tangential::coulomb;
  return d ? pick_friction<true>(f, e.gravity, e.rotation) : pick_friction<false>(f, e.gravity, e.rotation);
}

using Problems = std::vector<OptionProblem>;

void check_material(const Material& m, const std::string& key, Problems& out) {
  if (m.rigid) return;
  if (!(std::isfinite(m.E) && m.E > 0)) out.push_back({key + ".E", "Young's modulus must be > 0 Pa"});
  if (!(m.nu > -1 && m.nu < 0.5)) out.push_back({key + ".nu", "Poisson's ratio must be in (-1, 0.5)"});
}

}  // namespace

std::vector<OptionProblem> check_materials(const Material& particle, const Material& wall) {
  Problems p;
  check_material(particle, "particle.material", p);
  check_material(wall, "wall", p);
  if (particle.rigid && wall.rigid) p.push_back({"wall.rigid", "particle and wall cannot both be rigid"});
  return p;
}

std::vector<OptionProblem> check_effects(const EffectOptions& e) {
  Problems p;
  if (e.damping == Damping::viscoelastic && !(e.restitution > 0 && e.restitution <= 1))
    p.push_back({"effects.restitution", "must be in (0, 1]"});
  if (e.tangential == Tangential::coulomb) {
    if (!(std::isfinite(e.friction) && e.friction >= 0)) p.push_back({"effects.friction", "friction coefficient must be >= 0"});
    if (e.rotation == Rotation::none)
      p.push_back({"effects.rotation", "coulomb friction needs rotation: its torque would be dropped"});
  }
  if (e.gravity && !e.g.allFinite()) p.push_back({"effects.gravity", "must be finite"});
  return p;
}

std::vector<OptionProblem> check_integrator(const IntegratorOptions& in) {
  Problems p;
  if (!(in.dt >= 0 && std::isfinite(in.dt))) p.push_back({"integrator.dt", "time step must be > 0 s (0: automatic)"});
  if (in.dt == 0 && !(in.auto_fraction > 0 && in.auto_fraction <= 0.1))
    p.push_back({"integrator.auto_fraction", "must be in (0, 0.1]"});
  if (!(in.max_time >= 0 && std::isfinite(in.max_time)))
    p.push_back({"integrator.max_time", "must be >= 0 s (0: 50 single-contact times)"});
  else if (in.max_time > 0 && in.dt > 0 && in.dt >= in.max_time)
    p.push_back({"integrator.max_time", "must be longer than dt"});
  return p;
}

std::vector<OptionProblem> check_motion(double v0, const Eigen::Vector2d& v_tangential) {
  Problems p;
  if (!(std::isfinite(v0) && v0 > 0)) p.push_back({"impacts.v0", "impact speed must be > 0 m/s"});
  if (!v_tangential.allFinite()) p.push_back({"impacts.v_tangential", "must be finite"});
  return p;
}

std::vector<OptionProblem> check_mass(const MassProperties& m, bool needs_inertia) {
  Problems p;
  if (!(std::isfinite(m.mass) && m.mass > 0)) p.push_back({"particle.mass_kg", "mass must be > 0 kg"});
  if (needs_inertia) {
    const Eigen::Matrix3d& I = m.inertia;
    if (!(I.allFinite() && (I - I.transpose()).norm() <= 1e-12 * I.norm())) {
      p.push_back({"particle.inertia", "must be a finite symmetric tensor"});
    } else {
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
      if (!(ev[0] > 0) || ev[0] + ev[1] < ev[2] * (1 - 1e-12))
        p.push_back({"particle.inertia", "must be positive definite with principal moments obeying the triangle inequality"});
    }
  }
  return p;
}

std::vector<OptionProblem> check_spheres(const std::vector<Subsphere>& spheres) {
  Problems p;
  if (spheres.empty()) p.push_back({"particle.file", "the particle has no subspheres"});
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const auto& sp = spheres[k];
    if (!(sp.centre.allFinite() && std::isfinite(sp.radius) && sp.radius > 0))
      p.push_back({"particle.spheres[" + std::to_string(k) + "]", "needs a finite centre and a radius > 0"});
  }
  return p;
}

std::vector<OptionProblem> check(const ImpactOptions& o) {
  Problems p = check_materials(o.particle, o.wall);
  auto append = [&](Problems q) { p.insert(p.end(), q.begin(), q.end()); };
  append(check_spheres(o.spheres));
  append(check_motion(o.v0, o.v_tangential));
  append(check_mass(o.mass, o.effects.rotation != Rotation::none));
  append(check_effects(o.effects));
  append(check_integrator(o.integrator));
  return p;
}

ImpactEngine::ImpactEngine(const ImpactOptions& o) {
  if (const Problems p = check(o); !p.empty()) throw InputError("ImpactOptions", p.front().field, p.front().rule);
  auto s = std::make_unique<Setup>();
  const auto& e = o.effects;
  const Eigen::Matrix3d I = o.mass.inertia;
  if (e.rotation != Rotation::none) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
    const Eigen::Vector3d ev = es.eigenvalues();
    s->I_iso = I.trace() / 3;
    s->inv_I_iso = 1 / s->I_iso;
    s->I_min = e.rotation == Rotation::isotropic ? s->I_iso : ev.minCoeff();
    s->inv_I_body = I.inverse();
  }
  s->n = o.spheres.size();
  const double E_eff = effective_modulus(o.particle, o.wall), G_eff = effective_shear_modulus(o.particle, o.wall);
  s->m = o.mass.mass;
  s->inv_m = 1 / s->m;
  s->v0 = o.v0;
  s->vt = o.v_tangential;
  s->mu = e.friction;
  s->g = e.gravity ? e.g : Eigen::Vector3d::Zero();
  const double alpha = e.damping == Damping::viscoelastic ? tsuji_alpha(e.restitution) : 0.0;
  double K_min = std::numeric_limits<double>::infinity(), t_min = K_min, t_max = 0;  // t: single-subsphere contact times
  for (std::size_t k = 0; k < s->n; ++k) {
    const auto& sp = o.spheres[k];
    s->body.push_back(sp.centre);
    s->r.push_back(sp.radius);
    // Against a plane the effective radius is the subsphere's own.
    const double K = hertz_stiffness(E_eff, sp.radius);
    s->K.push_back(K);
    s->eta.push_back(alpha * std::sqrt(s->m * K));
    s->shear.push_back(mindlin_factor(G_eff, sp.radius));
    const double t_c = hertz_impact(K, s->m, o.v0).t_contact;
    t_min = std::min(t_min, t_c);
    t_max = std::max(t_max, t_c);
    s->reach = std::max(s->reach, sp.centre.norm());
    s->dist.push_back(sp.centre.norm());
    K_min = std::min(K_min, K);
  }
  const auto& in = o.integrator;
  s->dt = in.dt > 0 ? in.dt : in.auto_fraction * t_min;
  s->max_time = in.max_time > 0 ? in.max_time : 50 * t_max;
  // Only now known for an automatic step or limit.
  require(s->dt < s->max_time, "ImpactOptions", "integrator.max_time", "must be longer than dt (the step in use)");
  // Skin: twice the deepest overlap any one subsphere could reach with all the kinetic energy,
  // and at least four steps of the fastest motion energy allows (speed v_max, plus gravity over
  // the whole time limit, and spin ω_max = v_max √(m/I_min) at distance `reach`).
  const double v2 = o.v0 * o.v0 + o.v_tangential.squaredNorm();
  const double v_max = std::sqrt(v2) + (e.gravity ? e.g.norm() * s->max_time : 0.0);
  const double w_max = e.rotation == Rotation::none ? 0.0 : v_max * std::sqrt(s->m / s->I_min);
  s->skin = std::max(2 * std::pow(5 * s->m * v2 / (4 * K_min), 0.4), 4 * (v_max + w_max * s->reach) * s->dt);
  s->brute_force = in.brute_force;
  s->endpoint = in.endpoint_correction;
  s->contact = contact_body(o);
  s->loop = pick_loop(e);
  s_ = std::move(s);
}

ImpactEngine::~ImpactEngine() = default;
ImpactEngine::ImpactEngine(ImpactEngine&&) noexcept = default;

ImpactResult ImpactEngine::run(const Eigen::Quaterniond& q, Workspace& w) const { return s_->loop(*s_, q, w); }

ImpactResult ImpactEngine::run(const Eigen::Quaterniond& q) const {
  Workspace w;
  return run(q, w);
}

double ImpactEngine::dt() const { return s_->dt; }
double ImpactEngine::max_time() const { return s_->max_time; }

ImpactResult simulate_impact(const ImpactOptions& o, const Eigen::Quaterniond& q) { return ImpactEngine(o).run(q); }

}  // namespace qsphere::dem
