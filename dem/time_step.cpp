// The time-step guard (time_step.hpp). SI units. Thread-safety: pure functions.
#include "dem/time_step.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <vector>

#include "dem/hertz.hpp"

namespace qsphere::dem {

namespace {
// Ball k inside ball j (tangent inside included): it can touch the wall only through j's surface.
bool buried(const std::vector<Subsphere>& s, std::size_t k) {
  for (std::size_t j = 0; j < s.size(); ++j)
    if (j != k && s[j].radius >= s[k].radius && (s[j].centre - s[k].centre).norm() + s[k].radius <= s[j].radius) return true;
  return false;
}
}  // namespace

ContactTimeScale contact_time_scale(const ImpactOptions& o) {
  ContactTimeScale c;
  const auto& s = o.spheres;
  if (s.empty() || !(o.mass.mass > 0) || !(o.v0 > 0)) return c;
  const double E_eff = effective_modulus(o.particle, o.wall);
  // The lowest moment of inertia a contact can turn the particle about (none: no rotation).
  double I_min = std::numeric_limits<double>::infinity();
  if (o.effects.rotation == Rotation::isotropic) I_min = o.mass.inertia.trace() / 3;
  else if (o.effects.rotation == Rotation::full)
    I_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(o.mass.inertia).eigenvalues().minCoeff();
  // T_c grows as m_eff^(2/5) r^(-1/5): the largest, farthest subsphere gives the shortest
  // contact, the smallest the shortest Rayleigh time. Each is the first in its order that is not
  // buried in another subsphere (a buried one touches the wall only through its container).
  std::vector<double> t(s.size()), m_eff(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double lever2 = s[k].centre.squaredNorm();
    m_eff[k] = 1.0 / (1.0 / o.mass.mass + (std::isfinite(I_min) ? lever2 / I_min : 0.0));
    t[k] = hertz_impact(hertz_stiffness(E_eff, s[k].radius), m_eff[k], o.v0).t_contact;
  }
  auto first_touching = [&](auto less) {
    std::vector<std::size_t> order(s.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(), less);
    for (std::size_t i = 0; i < order.size() && i < 256; ++i)
      if (!buried(s, order[i])) return order[i];
    return order[std::min<std::size_t>(256, order.size() - 1)];
  };
  const std::size_t k = first_touching([&](std::size_t a, std::size_t b) { return t[a] < t[b] || (t[a] == t[b] && a < b); });
  c = {t[k], k, s[k].radius, m_eff[k], 0.0};
  if (!o.particle.rigid) {
    const std::size_t j = first_touching([&](std::size_t a, std::size_t b) {
      return s[a].radius < s[b].radius || (s[a].radius == s[b].radius && a < b);
    });
    const double G = o.particle.E / (2 * (1 + o.particle.nu));
    c.t_rayleigh = std::numbers::pi * s[j].radius * std::sqrt(o.particle.density / G) / (0.1631 * o.particle.nu + 0.8766);
  }
  return c;
}

TimeStepCheck check_time_step(const ImpactOptions& o, double dt, const TimeStepBounds& b) {
  TimeStepCheck r;
  r.scale = contact_time_scale(o);
  if (!(r.scale.t_contact > 0 && std::isfinite(r.scale.t_contact)) || !(dt > 0)) return r;
  r.steps_per_contact = r.scale.t_contact / dt;
  const bool dissipative = o.effects.damping != Damping::none || o.effects.tangential != Tangential::none;
  const double refuse_below = dissipative ? b.dissipative_refuse_below : b.refuse_below;
  const double warn_below = dissipative ? b.dissipative_warn_below : b.warn_below;
  if (r.steps_per_contact > b.warn_above) {
    // Too fine to gain anything: 15 500 steps already give F_max to 1e-9 (bench dem).
    r.verdict = StepVerdict::warn;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "the step %.3g s resolves the shortest contact this particle can have (%.3g s) in %.3g steps, more than %g: each "
                  "impact takes that many steps for no accuracy (F_max is within 1e-9 from ~1.5e4 steps); dt = \"auto\" takes 200",
                  dt, r.scale.t_contact, r.steps_per_contact, b.warn_above);
    r.message = buf;
    return r;
  }
  if (r.steps_per_contact >= warn_below) return r;
  r.verdict = r.steps_per_contact < refuse_below ? StepVerdict::refuse : StepVerdict::warn;
  const bool refuse = r.verdict == StepVerdict::refuse;
  char rayleigh[96] = "";
  if (r.scale.t_rayleigh > 0) std::snprintf(rayleigh, sizeof rayleigh, "; dt is %.2g x the Rayleigh time %.3g s", dt / r.scale.t_rayleigh, r.scale.t_rayleigh);
  char buf[800];
  std::snprintf(buf, sizeof buf,
                "the step %.3g s resolves the shortest contact this particle can have (%.3g s: subsphere %zu, radius %.3g m, "
                "effective mass %.3g kg, at v0 = %g m/s) in %.2g steps, %s %g%s (%s)%s; dt <= %.2g s gives %g steps, or "
                "dt = \"auto\" (1/200 of the contact time)",
                dt, r.scale.t_contact, r.scale.subsphere, r.scale.radius, r.scale.effective_mass, o.v0, r.steps_per_contact,
                refuse ? "fewer than" : "below", refuse ? refuse_below : warn_below, dissipative ? " with damping or friction" : "",
                refuse ? "the worst F_max error passes 1 %" : "the worst F_max error passes 1e-3", rayleigh,
                r.scale.t_contact / warn_below, warn_below);
  r.message = buf;
  return r;
}

}  // namespace qsphere::dem
