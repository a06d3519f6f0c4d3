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
#include "dem/viscoelastic.hpp"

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

template <bool kDamp, bool kFric, bool kGrav, Rotation kRot>
// flatten: the step loop inlines its small Eigen and quaternion helpers (GCC stops doing so on
// its own once the file has many instantiations, which cost 20 %).
[[gnu::flatten]] ImpactResult impact_loop(const ImpactEngine::Setup& s, const Quaterniond& q0, ImpactEngine::Workspace& w) {
  constexpr bool kSpin = kRot != Rotation::none;
  const double dt = s.dt, h = 0.5 * dt;
  Quaterniond q = q0.normalized();
  Eigen::Matrix3d R = q.toRotationMatrix();
  w.gap.resize(s.n);
  w.offset.resize(s.n);
  w.state.assign(s.n, 0);
  if constexpr (kFric) {
    w.ft.assign(s.n, Eigen::Vector2d::Zero());
    w.kt.assign(s.n, 0.0);
  }
  // Analytic first contact: the lowest point on the wall at t = 0.
  double low = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.n; ++k) {
    w.offset[k] = R * s.body[k];
    low = std::min(low, w.offset[k].z() - s.r[k]);
  }
  Vector3d x(0, 0, -low), v(s.vt.x(), s.vt.y(), -s.v0), L = Vector3d::Zero(), omega = Vector3d::Zero();
  auto world_omega = [&](const Eigen::Matrix3d& Rm, const Vector3d& Lw) -> Vector3d {
    if constexpr (kRot == Rotation::isotropic) return Lw * s.inv_I_iso;
    else return Rm * (s.inv_I_body * (Rm.transpose() * Lw));
  };
  // Candidates: the subspheres within `skin` of the wall. A subsphere not listed was farther
  // than skin when the list was built and has since come closer by at most `moved`, so the list
  // is rebuilt before moved could reach skin: no contact is ever missed.
  double moved = 0;
  auto rebuild = [&](bool fresh) {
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
    moved = 0;
  };
  rebuild(true);

  const double E0 = 0.5 * s.m * v.squaredNorm() - (kGrav ? s.m * s.g.dot(x) : 0.0);
  // Work of damping and tangential forces, booked per half-kick as the integrator applies them,
  // so energy_error measures the conservative (Hertz) integration error alone. (The endpoint
  // impulse joins the second half-kick's velocity, shifting the booked work by O(F_d J dt / m).)
  double W_diss = 0;
  Vector3d F = Vector3d::Zero(), T = Vector3d::Zero(), F_diss = Vector3d::Zero(), T_diss = Vector3d::Zero();
  if constexpr (kGrav) F = s.m * s.g;

  ImpactResult res;
  double t = 0, phase_start = 0, last_separation = 0;
  int in_contact = 0;
  const auto max_steps = std::uint64_t(std::ceil(s.max_time / dt));
  std::uint64_t step = 0;
  for (; step < max_steps; ++step) {
    // Kick, then drift.
    const Vector3d v_half = v + (F * s.inv_m) * h;
    Vector3d L_half = L, w_half = Vector3d::Zero();
    if constexpr (kSpin) L_half = L + T * h;
    double spin_bound = 0;
    if constexpr (kRot == Rotation::isotropic) {
      w_half = L_half * s.inv_I_iso;
      // |ω|₁ ≥ |ω|₂: a bound without a square root on the step's critical path.
      spin_bound = std::abs(w_half.x()) + std::abs(w_half.y()) + std::abs(w_half.z());
    } else if constexpr (kRot == Rotation::full) {
      spin_bound = L_half.norm() / s.I_min;
    }
    // ω from the half-kicked L at the orientation before the drift.
    Vector3d w_start = w_half;
    if constexpr (kRot == Rotation::full) w_start = world_omega(R, L_half);
    if constexpr (kDamp || kFric) {
      W_diss += F_diss.dot(v + v_half) * (0.5 * h);
      if constexpr (kSpin) W_diss += T_diss.dot(omega + w_start) * (0.5 * h);
    }
    // (The skin is at least 4 steps of the fastest possible motion, so one rebuild suffices.)
    const double step_motion = (std::abs(v_half.z()) + spin_bound * s.reach) * dt;
    if (moved + step_motion >= s.skin && !s.brute_force) rebuild(false);
    x += v_half * dt;
    if constexpr (kSpin) {
      if constexpr (kRot == Rotation::full) {
        // Implicit-midpoint-like update: ω at the half-rotated orientation (second order).
        const Eigen::Matrix3d R_mid = (exp_map(w_start * h) * q).toRotationMatrix();
        w_half = world_omega(R_mid, L_half);
      }
      // The product of unit quaternions drifts from unit length by rounding only; one Newton step
      // q·(3 − |q|²)/2 restores it to O(ε²) without a square root or division.
      q = exp_map(w_half * dt) * q;
      q.coeffs() *= 0.5 * (3 - q.squaredNorm());
      R = q.toRotationMatrix();
    }
    moved += step_motion;
    const double t_new = t + dt;

    // Forces at the new positions (velocity-dependent parts with the half-step velocity).
    // The damping force at t+dt needs the velocity there, which the second kick has not made
    // yet: predicted with the previous forces (error O(dt²); the half-step velocity would lag by
    // O(dt) and shift the restitution by ~1e-4).
    Vector3d v_pred = v_half, w_pred = w_half;
    if constexpr (kDamp) {
      v_pred = v_half + (F * s.inv_m) * h;
      if constexpr (kSpin) w_pred = world_omega(R, L_half + T * h);
    }
    F = Vector3d::Zero();
    T = Vector3d::Zero();
    if constexpr (kDamp || kFric) {
      F_diss.setZero();
      T_diss.setZero();
    }
    double Fn_total = 0, first_onset = t_new, final_off = t;
    // Endpoint corrections of this step: normal impulse (N·s) and its moment o × (0, 0, J).
    double J_end = 0, Tx_end = 0, Ty_end = 0;
    int count = 0;
    for (const std::uint32_t k : w.candidates) {
      if constexpr (kSpin) w.offset[k] = R * s.body[k];
      const Vector3d& o = w.offset[k];
      const double gap = x.z() + (o.z() - s.r[k]), gap_old = w.gap[k];
      w.gap[k] = gap;
      std::uint8_t& st = w.state[k];
      if (gap < 0) {
        if (!(st & kTouching)) {  // onset inside the step, by linear interpolation of the gap
          first_onset = std::min(first_onset, t + dt * gap_old / (gap_old - gap));
          if (s.endpoint) {
            const double J = -endpoint_impulse(s.K[k], (gap_old - gap) / dt, -gap / (gap_old - gap), dt);
            J_end += J;
            Tx_end += o.y() * J;
            Ty_end -= o.x() * J;
          }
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
          F_diss.z() += Fd;
          if constexpr (kSpin) T_diss += o.cross(Vector3d(0, 0, Fd));
        }
        Fk.z() = Fn;
        Fn_total += Fn;
        if constexpr (kFric) {
          const Vector3d arm = o - Vector3d(0, 0, s.r[k] - 0.5 * delta);
          const Vector3d vc = v_half + w_half.cross(arm);
          bool sliding = false;
          const double kt = s.shear[k] * std::sqrt(delta);
          const Eigen::Vector2d Ft = coulomb_force(kt, w.kt[k], s.mu, Fn, Eigen::Vector2d(vc.x(), vc.y()) * dt, w.ft[k], sliding);
          w.kt[k] = kt;
          Fk.x() = Ft.x();
          Fk.y() = Ft.y();
          const Vector3d Tt = arm.cross(Vector3d(Ft.x(), Ft.y(), 0));
          F_diss += Vector3d(Ft.x(), Ft.y(), 0);
          T_diss += Tt;
          T += Tt;
        }
        F += Fk;
        if constexpr (kSpin) T += o.cross(Vector3d(0, 0, Fn));
      } else if (st & kTouching) {  // separation inside the step
        final_off = std::max(final_off, t + dt * (-gap_old) / (gap - gap_old));
        if (s.endpoint) {
          const double J = -endpoint_impulse(s.K[k], (gap - gap_old) / dt, -gap_old / (gap - gap_old), dt);
          J_end += J;
          Tx_end += o.y() * J;
          Ty_end -= o.x() * J;
        }
        st &= std::uint8_t(~kTouching);
        if constexpr (kFric) {
          w.ft[k].setZero();
          w.kt[k] = 0;
        }
      }
    }
    if constexpr (kGrav) F += s.m * s.g;
    // Kick.
    v = v_half + (F * s.inv_m) * h;
    v.z() += J_end * s.inv_m;
    if constexpr (kSpin) {
      L = L_half + T * h + Vector3d(Tx_end, Ty_end, 0);
      const Vector3d w_end = world_omega(R, L);
      if constexpr (kDamp || kFric) W_diss += T_diss.dot(world_omega(R, L_half) + w_end) * (0.5 * h);
      omega = w_end;
    }
    if constexpr (kDamp || kFric) W_diss += F_diss.dot(v_half + v) * (0.5 * h);
    t = t_new;

    // Statistics.
    res.contacts_max = std::max(res.contacts_max, count);
    if (in_contact == 0 && count > 0) {
      phase_start = first_onset;
      ++res.contact_phases;
    } else if (in_contact > 0 && count == 0) {
      res.t_in_contact += final_off - phase_start;
      last_separation = final_off;
    }
    in_contact = count;
    // The force exists at the steps: its largest sample, as LAMMPS, LIGGGHTS and Yade report it.
    res.f_max = std::max(res.f_max, Fn_total);

    // Done when no subsphere can come back to the wall (for gravity: before the centre's apex,
    // where the rise v_z t − g t²/2 is at least v_z t / 2).
    if (count == 0 && res.contact_phases > 0 && v.z() > 0 && !s.brute_force) {
      const double vz = kGrav ? 0.5 * v.z() : v.z();
      const double wn = omega.norm();
      bool again = false;
      if constexpr (kRot == Rotation::full) {
        // Torque-free: L is fixed and ω·L = 2E_rot, so ω = Ω_L L̂ + ω⊥ with Ω_L = 2E_rot/|L|
        // constant and |ω⊥|² ≤ ω_b² − Ω_L², ω_b = min(|L|, √(2 E_rot I_min))/I_min. In the frame
        // turning about L̂ at Ω_L a point drifts at most |ω⊥||X_k| per unit time, so its height is
        // at least the constant-ω orbit's with the rise vz reduced by that drift.
        const double Ln = L.norm(), E_rot = 0.5 * omega.dot(L);
        const double w_b = Ln > 0 ? std::min(Ln, std::sqrt(2 * E_rot * s.I_min)) / s.I_min : 0.0;
        const double Om = Ln > 0 ? 2 * E_rot / Ln : 0.0, w_perp = std::sqrt(std::max(0.0, w_b * w_b - Om * Om));
        const Vector3d spin = Ln > 0 ? Vector3d(Om * L / Ln) : Vector3d::Zero();
        for (std::size_t k = 0; k < s.n && !again; ++k) {
          if (!(w.state[k] & kListed) && !may_return(w.gap[k] - moved, vz, w_b * s.dist[k], 2 * s.dist[k])) continue;
          const Vector3d o = R * s.body[k];
          const double gap = x.z() + (o.z() - s.r[k]), vz_k = vz - w_perp * s.dist[k];
          again = vz_k > 0 ? orbit_may_return(gap, vz_k, o, spin) : may_return(gap, vz, w_b * s.dist[k], o.z() + s.dist[k]);
        }
      } else {
        // Constant ω (or none) in free flight: every centre circles the axis; checked exactly
        // for all subspheres, listed or not.
        for (std::size_t k = 0; k < s.n && !again; ++k) {
          // An unlisted subsphere is cleared first by a bound (gap ≥ gap at the rebuild − moved,
          // speed ≤ |ω| |X_k|, drop ≤ 2|X_k|), without rotating it.
          if (!(w.state[k] & kListed) && !may_return(w.gap[k] - moved, vz, wn * s.dist[k], 2 * s.dist[k])) continue;
          const Vector3d o = kSpin ? Vector3d(R * s.body[k]) : w.offset[k];
          again = orbit_may_return(x.z() + (o.z() - s.r[k]), vz, o, omega);
        }
      }
      if (!again) break;
    }
  }
  // The loop breaks inside step `step` (which then counts) or runs out after max_steps.
  const bool ended_early = step < max_steps;
  res.complete = ended_early || (s.brute_force && in_contact == 0);
  res.steps = step + (ended_early ? 1 : 0);
  res.t_contact = last_separation;
  res.v = v;
  res.w = omega;
  res.restitution = v.z() / s.v0;
  const double E_trans = 0.5 * s.m * v.squaredNorm(), E_rot = kSpin ? 0.5 * omega.dot(L) : 0.0;
  res.rotational_energy_fraction = E_rot / (E_trans + E_rot);
  double E_el = 0;
  for (const std::uint32_t k : w.candidates) E_el += hertz_energy(s.K[k], -w.gap[k]);
  const double E1 = E_trans + E_rot + E_el - (kGrav ? s.m * s.g.dot(x) : 0.0);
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

void require(bool ok, const std::string& rule) {
  if (!ok) throw std::invalid_argument(rule);
}

void check_material(const Material& m, const std::string& what) {
  if (m.rigid) return;
  require(std::isfinite(m.E) && m.E > 0, what + " Young's modulus E must be > 0");
  require(m.nu > -1 && m.nu < 0.5, what + " Poisson's ratio must be in (-1, 0.5)");
}

}  // namespace

ImpactEngine::ImpactEngine(const ImpactOptions& o) {
  auto s = std::make_unique<Setup>();
  require(!o.spheres.empty(), "the particle has no subspheres");
  check_material(o.particle, "particle");
  check_material(o.wall, "wall");
  require(!(o.particle.rigid && o.wall.rigid), "particle and wall cannot both be rigid");
  require(std::isfinite(o.v0) && o.v0 > 0, "impact speed v0 must be > 0");
  require(std::isfinite(o.mass.mass) && o.mass.mass > 0, "mass must be > 0");
  const auto& e = o.effects;
  if (e.damping == Damping::viscoelastic)
    require(e.restitution > 0 && e.restitution <= 1, "restitution must be in (0, 1]");
  if (e.tangential == Tangential::coulomb) {
    require(std::isfinite(e.friction) && e.friction >= 0, "friction coefficient must be >= 0");
    require(e.rotation != Rotation::none, "coulomb friction needs rotation (the torque it makes would be dropped)");
  }
  if (e.gravity) require(e.g.allFinite(), "gravity must be finite");
  const Eigen::Matrix3d I = o.mass.inertia;
  if (e.rotation != Rotation::none) {
    require(I.allFinite() && (I - I.transpose()).norm() <= 1e-12 * I.norm(), "inertia tensor must be symmetric");
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
    const Eigen::Vector3d ev = es.eigenvalues();
    require(ev.minCoeff() > 0, "inertia tensor must be positive definite");
    require(ev[0] + ev[1] >= ev[2] * (1 - 1e-12), "principal moments must satisfy the triangle inequality");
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
  require(o.v_tangential.allFinite(), "tangential velocity must be finite");
  s->vt = o.v_tangential;
  s->mu = e.friction;
  s->g = e.gravity ? e.g : Eigen::Vector3d::Zero();
  const double alpha = e.damping == Damping::viscoelastic ? tsuji_alpha(e.restitution) : 0.0;
  double K_min = std::numeric_limits<double>::infinity(), t_min = K_min, t_max = 0;  // t: single-subsphere contact times
  for (std::size_t k = 0; k < s->n; ++k) {
    const auto& sp = o.spheres[k];
    require(sp.centre.allFinite() && std::isfinite(sp.radius) && sp.radius > 0,
            "subsphere " + std::to_string(k) + " needs a finite centre and a radius > 0");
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
  require(in.dt >= 0 && std::isfinite(in.dt), "dt must be > 0 or auto");
  require(in.max_time >= 0 && std::isfinite(in.max_time), "max_time must be >= 0 (0: 50 single-contact times)");
  require(in.dt > 0 || (in.auto_fraction > 0 && in.auto_fraction <= 0.1), "auto dt fraction must be in (0, 0.1]");
  s->dt = in.dt > 0 ? in.dt : in.auto_fraction * t_min;
  s->max_time = in.max_time > 0 ? in.max_time : 50 * t_max;
  require(s->dt < s->max_time, "dt must be shorter than the impact time limit");
  // Skin: twice the deepest overlap any one subsphere could reach with all the kinetic energy,
  // and at least four steps of the fastest motion energy allows (speed v_max, plus gravity over
  // the whole time limit, and spin ω_max = v_max √(m/I_min) at distance `reach`).
  const double v2 = o.v0 * o.v0 + o.v_tangential.squaredNorm();
  const double v_max = std::sqrt(v2) + (e.gravity ? e.g.norm() * s->max_time : 0.0);
  const double w_max = e.rotation == Rotation::none ? 0.0 : v_max * std::sqrt(s->m / s->I_min);
  s->skin = std::max(2 * std::pow(5 * s->m * v2 / (4 * K_min), 0.4), 4 * (v_max + w_max * s->reach) * s->dt);
  s->brute_force = in.brute_force;
  s->endpoint = in.endpoint_correction;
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
