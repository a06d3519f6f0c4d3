// The non-template parts of the patch integrator: quadrature tables, meridian pieces, arc points
// in a patch frame, latitude crossings, and the antipole decision by winding. Units of the
// arrangement. Thread-safety: pure functions (the Legendre table is built once, thread-safely).
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/circle_constraints.hpp"

#include <gsl/gsl_integration.h>

#include <cmath>

namespace qsphere {

namespace patch {

const Legendre& legendre10() {
  static const Legendre l = [] {
    Legendre t;
    constexpr int n = 10;
    gsl_integration_glfixed_table* g = gsl_integration_glfixed_table_alloc(n);
    t.x.resize(n);
    t.w.resize(n);
    for (int i = 0; i < n; ++i) gsl_integration_glfixed_point(-1, 1, i, &t.x[i], &t.w[i], g);
    gsl_integration_glfixed_table_free(g);
    return t;
  }();
  return l;
}

void meridian_pieces(const Frame& F, double t0, double t1, std::vector<double>& cuts) {
  cuts.clear();
  cuts.push_back(t0);
  const double w = (F.a > 0 && F.r > 0) ? std::abs(F.a - F.r) / std::sqrt(F.a * F.r) : 1.0;
  thread_local std::vector<double> graded;  // reused: no allocation per call
  graded.clear();
  // Graded down to w/2, but not below 1e-12 rad: a carrier through O (w = 0) would otherwise
  // never end the doubling; finer pieces than that resolve nothing in double.
  if (w < kMaxPiece)
    for (double h = std::max(0.5 * w, 1e-12); h < kMaxPiece; h *= 2) graded.push_back(kPi - h);
  std::sort(graded.begin(), graded.end());
  double last = t0;
  auto add_until = [&](double target) {
    const int pieces = std::max(1, int(std::ceil((target - last) / kMaxPiece)));
    const double h = (target - last) / pieces;
    for (int q = 1; q <= pieces; ++q) cuts.push_back(q == pieces ? target : last + q * h);
    last = target;
  };
  for (double g : graded)
    if (g > last && g < t1) add_until(g);
  if (t1 > last) add_until(t1);
}

ArcPoint arc_point(const Frame& F, const PatchArc& arc, double t) {
  const Eigen::Vector3d n = (arc.circle.at(t) - F.X) / F.r;
  const Eigen::Vector3d dn = arc.circle.tangent(t) / F.r;
  const double x = n.dot(F.b1), y = n.dot(F.b2), zc = n.dot(F.pole);
  const double rho2 = x * x + y * y;
  ArcPoint a{};
  if (!(rho2 > 1e-30)) {
    a.at_pole = true;
    return a;
  }
  const double rho = std::sqrt(rho2);
  a.theta = std::atan2(rho, zc);
  a.cphi = x / rho;
  a.sphi = y / rho;
  a.dphi = (x * dn.dot(F.b2) - y * dn.dot(F.b1)) / rho2;
  return a;
}

void latitude_crossings(const Frame& F, const PatchArc& arc, double b, std::vector<double>& out) {
  const double A = arc.circle.radius * arc.circle.e1.dot(F.pole) / F.r;
  const double B = arc.circle.radius * arc.circle.e2.dot(F.pole) / F.r;
  const double C = std::cos(b) - (arc.circle.centre - F.X).dot(F.pole) / F.r;
  arcs::trig_crossings(A, B, C, arc.t0, arc.t1, out);
}

}  // namespace patch

void decide_antipoles(PatchArrangement& s, const PatchMembership& inside) {
  using namespace patch;
  tbb::parallel_for(std::size_t(0), s.patches.size(), [&](std::size_t kk) {
    const auto k = std::uint32_t(kk);
    Patch& P = s.patches[k];
    P.antipole = false;
    if (!s.integrable(k)) return;
    const Frame F(P);
    if (P.arcs.empty()) {
      P.antipole = inside(k, F.X - F.r * F.pole);
      return;
    }
    double sum = 0, err = 0, work[4];
    for (std::uint32_t ai : P.arcs) {
      const PatchArc& arc = s.arcs[ai];
      const double sign = arc.left == k ? 1.0 : -1.0;
      auto f = [&](double t, double* v) {
        const ArcPoint a = arc_point(F, arc, t);
        v[0] = a.at_pole ? 0.0 : sign * a.dphi;
      };
      // The winding number is an integer: 1e-6 is ample to round it.
      adaptive_gk(f, arc.t0, arc.t1, 1e-6, 0, 1, &sum, &err, work);
    }
    const double north = inside(k, F.X + F.r * F.pole) ? 1.0 : 0.0;
    P.antipole = std::lround(north - sum / (2 * kPi)) == 1;
  });
}

}  // namespace qsphere
