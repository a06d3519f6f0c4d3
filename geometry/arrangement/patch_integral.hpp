// The one boundary integrator over a sphere-patch arrangement. On a patch of carrier k, with n the
// unit normal (n-space = the carrier's unit sphere), θ the angle of n from the patch's pole and φ
// its azimuth, any integral is
//     ∫_P f dσ = Σ_arcs ∫ G(θ(t), φ(t)) φ'(t) dt + [−pole ∈ P] ∫_{S²} f dσ,  G = ∫₀^θ f sinθ' dθ',
// the arcs walked with P on the left: adaptive Gauss–Kronrod 7–15 along the arcs of the meridian
// integrals G, which the integrand supplies. Included by geometry/'s integrating builders and by
// tests with integrands of their own; it needs TBB. Lengths in the arrangement's unit. Thread-safety: integrate_patches is
// reentrant (TBB over patches inside; reductions in patch order, so results do not depend on the
// thread count).
#pragma once

#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <Eigen/Geometry>  // Frame: unitOrthogonal, cross
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/arrangement/patch_arrangement.hpp"

namespace qsphere::patch {

inline constexpr double kPi = std::numbers::pi;

// Gauss–Kronrod 7–15 (QUADPACK): Kronrod nodes x_k, weights, Gauss weights on x_1, x_3, x_5, x_7.
inline constexpr double kXgk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                                   0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                                   0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                                   0.207784955007898467600689403773245, 0.0};
inline constexpr double kWgk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                   0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                   0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                   0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                  0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

/// 10-point Gauss–Legendre nodes and weights on [−1, 1] (from GSL's tables), for meridian rules.
struct Legendre {
  std::vector<double> x, w;
};
const Legendre& legendre10();

/// Meridian pieces no longer than this keep 10-point Gauss–Legendre at ~1e-16 for integrands
/// analytic within |Im θ| ≳ 0.3 (every carrier not passing within ~0.05 R of O).
inline constexpr double kMaxPiece = 0.35;

/// The integration frame of a patch in n-space: pole, b1, b2 right-handed; X, r the carrier, a = |X|.
struct Frame {
  Eigen::Vector3d X, pole, b1, b2;
  double a = 0, r = 0;
  explicit Frame(const Patch& p) : X(p.centre), pole(p.pole), a(p.centre.norm()), r(p.radius) {
    b1 = pole.unitOrthogonal();
    b2 = pole.cross(b1);
  }
  /// |p| for the carrier point at polar angle θ (cos θ = cos_t), valid when pole = X̂.
  double norm_p(double cos_t) const { return std::sqrt(std::max(0.0, a * a + r * r + 2 * a * r * cos_t)); }
};

/// Piece boundaries for a meridian integral over [t0, t1] ⊂ [0, π]: pieces ≤ kMaxPiece, graded
/// geometrically towards θ = π when the carrier passes within δ = |a − r| of O, where the radial
/// integrands vary on the scale w = δ/√(ar) near θ = π.
void meridian_pieces(const Frame& F, double t0, double t1, std::vector<double>& cuts);

/// A point of an arc in the patch frame: θ, cos φ, sin φ and dφ/dt at parameter t.
struct ArcPoint {
  double theta, cphi, sphi, dphi;
  bool at_pole;
};
ArcPoint arc_point(const Frame& F, const PatchArc& arc, double t);

/// Values of t in (t0, t1) where the arc crosses the latitude θ = b (cos θ = n·pole), appended.
void latitude_crossings(const Frame& F, const PatchArc& arc, double b, std::vector<double>& out);

/// Adaptive Gauss–Kronrod over [t0, t1] of a vector function f(t, out) of `width` components:
/// adds the Kronrod value to `sum` and |Kronrod − Gauss| to `err`, bisecting until every
/// component's |K − G| ≤ tol (the tolerance halves with each bisection) or is down to the
/// rounding of that component on the interval (50 ε ∫|f|, QUADPACK's floor), at depth 30, or
/// once kMaxGkLeaves intervals of one top-level call are kept (each pending one then keeps its
/// rule: at most ~30 more): a tolerance below what double can
/// resolve ends at the rounding level, in bounded time, with the error reported. `work` holds
/// 4·width doubles of scratch (the evaluation, the two rules, ∫|f|).
inline constexpr std::size_t kMaxGkLeaves = std::size_t(1) << 14;

template <class F>
void adaptive_gk(F& f, double t0, double t1, double tol, int depth, std::size_t width, double* sum, double* err,
                 double* work, std::size_t* leaves = nullptr) {
  std::size_t own = 0;
  if (!leaves) leaves = &own;
  const double c = 0.5 * (t0 + t1), h = 0.5 * (t1 - t0);
  double* v = work;
  double* K = work + width;
  double* G = work + 2 * width;
  double* A = work + 3 * width;
  std::fill(K, K + 3 * width, 0.0);
  for (int i = 0; i < 15; ++i) {
    const int k = i < 8 ? i : 14 - i;
    const double x = i < 8 ? -kXgk[i] : kXgk[14 - i];
    f(c + h * x, v);
    for (std::size_t j = 0; j < width; ++j) {
      K[j] += kWgk[k] * v[j];
      A[j] += kWgk[k] * std::abs(v[j]);
      if (k % 2 == 1) G[j] += kWg[k / 2] * v[j];
    }
  }
  bool done = depth >= 30 || h < 1e-13 || *leaves + 1 >= kMaxGkLeaves;
  bool converged = true;
  for (std::size_t j = 0; j < width; ++j) {
    K[j] *= h;
    G[j] *= h;
    const double e = std::abs(K[j] - G[j]);
    // Converged: within the tolerance, or at the rounding of ∫|f| (finer cannot help).
    converged = converged && (e <= tol || e <= 50 * std::numeric_limits<double>::epsilon() * std::abs(h) * A[j]);
  }
  if (done || converged) {
    for (std::size_t j = 0; j < width; ++j) {
      sum[j] += K[j];
      err[j] += std::abs(K[j] - G[j]);
    }
    ++*leaves;
    return;
  }
  // The rules of this interval are no longer needed: the halves reuse the scratch.
  adaptive_gk(f, t0, c, 0.5 * tol, depth + 1, width, sum, err, work, leaves);
  adaptive_gk(f, c, t1, 0.5 * tol, depth + 1, width, sum, err, work, leaves);
}

/// Sums (and error estimates) of an integrand's components over all integrable patches.
struct PatchSums {
  std::vector<double> sum, err;
};

/// Integrates `in` over every integrable patch of `s` with total error budget `tol`, shared
/// equally by the patch–arc uses (a patch without arcs counts once); an integrand that splits its
/// arcs (at latitude breakpoints) gives each piece the budget of its share of the arc.
///
/// The integrand type provides:
///   std::size_t width() const;                         components
///   static constexpr bool kSplitsArcs;                 whether arcs are cut before integrating
///   Data prepare(const Frame&, std::uint32_t k) const; per-patch precomputation (any type)
///   void meridian(const Data&, const Frame&, const ArcPoint&, double* g) const;  G at (θ, φ)
///   void cuts(const Data&, const Frame&, const PatchArc&, std::vector<double>& c) const;  (if kSplitsArcs)
///   void finish(const Data&, const Frame&, const Patch&, double* sum, double* err) const;
///       the patch's own terms: the whole-carrier integral when Patch::antipole (or over its
///       wedge), inner-rule error bounds.
///
/// `per_patch`, when given, receives each patch's own sums (empty for the patches not integrated).
template <class Integrand>
PatchSums integrate_patches(const PatchArrangement& s, const Integrand& in, double tol,
                            std::vector<PatchSums>* per_patch = nullptr) {
  const std::size_t n = s.patches.size(), width = in.width();
  std::size_t uses = 0;
  for (std::uint32_t k = 0; k < n; ++k)
    uses += s.integrable(k) ? std::max<std::size_t>(1, s.patches[k].arcs.size()) : 0;
  const double budget = tol / double(std::max<std::size_t>(1, uses));
  std::vector<PatchSums> per(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) {
    if (!s.integrable(std::uint32_t(k))) return;
    const Frame F(s.patches[k]);
    const auto data = in.prepare(F, std::uint32_t(k));
    std::vector<double> sum(width, 0.0), err(width, 0.0), work(4 * width), g(width);
    std::vector<double> cuts;
    for (std::uint32_t ai : s.patches[k].arcs) {
      const PatchArc& arc = s.arcs[ai];
      const double sign = arc.left == k ? 1.0 : -1.0;
      auto f = [&](double t, double* v) {
        const ArcPoint a = arc_point(F, arc, t);
        if (a.at_pole) {
          std::fill(v, v + width, 0.0);
          return;
        }
        in.meridian(data, F, a, g.data());
        for (std::size_t j = 0; j < width; ++j) v[j] = sign * g[j] * a.dphi;
      };
      if constexpr (Integrand::kSplitsArcs) {
        cuts.assign({arc.t0, arc.t1});
        in.cuts(data, F, arc, cuts);
        std::sort(cuts.begin(), cuts.end());
        for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
          if (cuts[i + 1] > cuts[i])
            adaptive_gk(f, cuts[i], cuts[i + 1], budget * (cuts[i + 1] - cuts[i]) / (arc.t1 - arc.t0), 0, width,
                        sum.data(), err.data(), work.data());
      } else {
        adaptive_gk(f, arc.t0, arc.t1, budget, 0, width, sum.data(), err.data(), work.data());
      }
    }
    in.finish(data, F, s.patches[k], sum.data(), err.data());
    per[k].sum = std::move(sum);
    per[k].err = std::move(err);
  });
  PatchSums total{std::vector<double>(width, 0.0), std::vector<double>(width, 0.0)};
  for (const auto& r : per)
    for (std::size_t j = 0; j < r.sum.size(); ++j) {
      total.sum[j] += r.sum[j];
      total.err[j] += r.err[j];
    }
  if (per_patch) *per_patch = std::move(per);
  return total;
}

}  // namespace qsphere::patch
