// The single-contact prediction and the first-order reach criterion. SI units. Thread-safety:
// pure functions (the quadrature table is built once, thread-safely).
#include "dem/single_contact.hpp"

#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/hertz.hpp"

namespace qsphere::dem {

namespace {

// I(s) = ∫₀^s (1 − x^(5/2))^(−1/2) dx, the time to overlap s·δ_max in units of δ_max/v0, in two
// pieces on which 24-point Gauss–Legendre is exact to rounding: below x = 1/2 with x = v² (the
// integrand (1 − v⁵)^(−1/2) is analytic), above it with x = 1 − u² (2u/√(1 − (1 − u²)^(5/2)) is
// analytic for u² ≤ 1/2 and tends to 2/√(5/2) at u = 0, the endpoint singularity of the original).
double hertz_time(double s) {
  static const auto rule = [] {
    constexpr int n = 24;
    std::vector<double> x(n), w(n);
    gsl_integration_glfixed_table* t = gsl_integration_glfixed_table_alloc(n);
    for (int i = 0; i < n; ++i) gsl_integration_glfixed_point(0, 1, i, &x[i], &w[i], t);
    gsl_integration_glfixed_table_free(t);
    return std::pair(x, w);
  }();
  auto gl = [&](double a, double b, auto f) {
    double sum = 0;
    for (std::size_t i = 0; i < rule.first.size(); ++i) sum += rule.second[i] * f(a + (b - a) * rule.first[i]);
    return (b - a) * sum;
  };
  const double lo = std::min(s, 0.5);
  double I = gl(0.0, std::sqrt(lo), [](double v) { return 2 * v / std::sqrt(1 - v * v * v * v * v); });
  if (s > 0.5) {
    I += gl(std::sqrt(std::max(0.0, 1 - s)), std::sqrt(0.5), [](double u) {
      const double x = 1 - u * u, q = 1 - x * x * std::sqrt(x);
      return q > 0 ? 2 * u / std::sqrt(q) : 2 / std::sqrt(2.5);
    });
  }
  return I;
}

}  // namespace

ContactBody contact_body(const ImpactOptions& o) {
  ContactBody b;
  b.m = o.mass.mass;
  b.E_eff = effective_modulus(o.particle, o.wall);
  b.v0 = o.v0;
  switch (o.effects.rotation) {
    case Rotation::none: break;
    case Rotation::isotropic: b.inv_I = Eigen::Matrix3d::Identity() * (3 / o.mass.inertia.trace()); break;
    case Rotation::full: b.inv_I = o.mass.inertia.inverse(); break;
  }
  return b;
}

double effective_mass(const ContactBody& b, const Eigen::Vector3d& r, const Eigen::Vector3d& d) {
  const Eigen::Vector3d a = r.cross(d);
  return 1 / (1 / b.m + a.dot(b.inv_I * a));
}

SingleContact single_contact(const ContactBody& b, double radius, const Eigen::Vector3d& r, const Eigen::Vector3d& d) {
  SingleContact c;
  c.m_eff = effective_mass(b, r, d);
  c.K = hertz_stiffness(b.E_eff, radius);
  const HertzImpact h = hertz_impact(c.K, c.m_eff, b.v0);
  c.delta_max = h.delta_max;
  c.f_max = h.f_max;
  c.t_contact = h.t_contact;
  return c;
}

double turn_coefficient(const ContactBody& b, const SingleContact& c, const Eigen::Vector3d& r_k, const Eigen::Vector3d& r_j,
                        const Eigen::Vector3d& d) {
  return c.m_eff * (b.inv_I * r_k.cross(d)).cross(r_j - r_k).dot(d);
}

double reach_factor(double beta) {
  const double I1 = 0.5 * hertz_duration_factor();  // I(1): half the contact, in δ_max/v0
  // Compression (τ ≤ 1/2, v0 t = δ_max I(s)): (1 + β) s − β I(s); rebound (v0 t = δ_max (2I₁ − I(s))):
  // (1 + β) s − β (2I₁ − I(s)). Both meet at s = 1, the deepest point.
  double best = 1 + beta - beta * I1;
  if (beta > 0) {  // compression: stationary where √(1 − s^(5/2)) = β/(1 + β)
    const double q = beta / (1 + beta), s = std::pow(1 - q * q, 0.4);
    best = std::max(best, (1 + beta) * s - beta * hertz_time(s));
  } else if (beta < 0) {  // rebound: stationary where √(1 − s^(5/2)) = |β|/(1 − |β|), else at its end
    const double b = -beta;
    best = std::max(best, 2 * b * I1);  // s = 0: the end of the contact
    if (b < 0.5) {
      const double q = b / (1 - b), s = std::pow(1 - q * q, 0.4);
      best = std::max(best, (1 - b) * s + b * (2 * I1 - hertz_time(s)));
    }
  }
  return best;
}

bool reaches(double gap, const SingleContact& c, double beta) {
  // F(β) ≤ 1 + |β| (1 + 2I₁): most gaps are cleared without evaluating F.
  static const double duration = hertz_duration_factor();
  const double bound = 1 + std::abs(beta) * (1 + duration);
  if (gap >= c.delta_max * bound) return false;
  return gap < c.delta_max * reach_factor(beta);
}

}  // namespace qsphere::dem
