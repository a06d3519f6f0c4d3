// The support function's owner regions and their exact statistics. Region k is built from the
// ties with its candidate neighbours (kept arcs of the tie circles, as the outer surface keeps its
// creases), certified against every other subsphere by a bounding cap, then integrated in the
// frame with pole +z, where both measures have closed-form meridian integrals: W(θ) = (1 − cos θ)/4π
// (solid angle) and θ/2π² (the paper's angles); a zonal band is bounded by pieces of the region's
// arcs and arcs of its level circles, on which W holds too. A boundary through −z is handled by
// the wedge it leaves there.
// Normalised units (R = 1). Thread-safety: pure functions.
#include "geometry/statistics/support.hpp"
#include "geometry/base/bracketed_median.hpp"
#include "geometry/base/histogram.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "geometry/arrangement/circle_constraints.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_intersection.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"

namespace qsphere {

namespace {

using arcs::KeptArc;
using arcs::kept_arcs;
using arcs::kNoBreak;
using arcs::TrigConstraint;
using patch::ArcPoint;
using patch::Frame;
using patch::kPi;

// A region's certification margin: a subsphere is left out only when it loses to k by at least
// this much (/R) on the whole bounding cap, so rounding can never hide a boundary.
constexpr double kCertifyMargin = 1e-12;
// Regions below this solid angle (sr) count as ties of measure zero, not owners.
constexpr double kOwnerFloor = 1e-14;
// First candidates of a region: the subspheres with the nearest centres.
constexpr std::size_t kSeedNeighbours = 16;

SupportPoint support_of(const Particle& p, const Eigen::Vector3d& d) {
  SupportPoint s;
  double h1 = -std::numeric_limits<double>::infinity(), h2 = h1;
  for (std::uint32_t k = 0; k < p.spheres.size(); ++k) {
    const double h = p.spheres[k].centre.dot(d) + p.spheres[k].radius;
    if (h > h1) {  // strict: the lowest index wins a tie
      h2 = h1;
      s.runner_up = s.owner;
      h1 = h;
      s.owner = k;
    } else if (h > h2) {
      h2 = h;
      s.runner_up = k;
    }
  }
  s.h = h1;
  s.gap = h1 - h2;
  s.contact = p.spheres[s.owner].centre + p.spheres[s.owner].radius * d;
  return s;
}

// The tie circle of k and j on the unit sphere, (X_k − X_j)·d = R_j − R_k, axis from j towards k
// so region k lies on the left in +t; nullopt when one of them always wins.
std::optional<Circle3> tie_circle(const Sphere& k, const Sphere& j) {
  const Eigen::Vector3d w = k.centre - j.centre;
  const double n = w.norm(), c = j.radius - k.radius;
  if (!(n > 0) || !(std::abs(c) < n)) return std::nullopt;
  const double h = c / n;
  return make_circle(w / n * h, w, std::sqrt(std::max(0.0, 1 - h * h)));
}

// k's support minus l's along circle c: ≥ 0 where k is not beaten by l.
TrigConstraint beats(const Circle3& c, const Sphere& k, const Sphere& l, int id) {
  const Eigen::Vector3d w = k.centre - l.centre;
  return {c.radius * w.dot(c.e1), c.radius * w.dot(c.e2), (l.radius - k.radius) - w.dot(c.centre), id};
}

// A constraint that vanishes on the whole circle: l ties with k exactly where j does.
bool vanishes(const TrigConstraint& g) { return std::abs(g.A) <= 1e-12 && std::abs(g.B) <= 1e-12 && std::abs(g.C) <= 1e-12; }

bool wins_all(const std::vector<Sphere>& s, std::uint32_t k, const std::vector<std::uint32_t>& against,
              const Eigen::Vector3d& d) {
  const double hk = s[k].centre.dot(d) + s[k].radius;
  for (std::uint32_t l : against)
    if (s[l].centre.dot(d) + s[l].radius > hk) return false;
  return true;
}

// The boundary of region k against `cand`: the kept arcs of each tie circle. When another
// subsphere ties with k on the same circle, the circle is kept once (for the lower index) if both
// keep k on the same side, and the region is empty (it lies on the circle) if they face apart:
// `flat` is then set.
struct BoundaryArc {
  std::uint32_t j;
  Circle3 circle;
  KeptArc arc;
};
std::vector<BoundaryArc> boundary_of(const std::vector<Sphere>& s, std::uint32_t k, const std::vector<std::uint32_t>& cand,
                                     bool& flat) {
  std::vector<BoundaryArc> out;
  std::vector<TrigConstraint> cons;
  flat = false;
  for (std::uint32_t j : cand) {
    const auto c = tie_circle(s[k], s[j]);
    if (!c) continue;
    cons.clear();
    bool drop = false;
    for (std::uint32_t l : cand) {
      if (l == j) continue;
      const TrigConstraint g = beats(*c, s[k], s[l], int(l));
      if (!vanishes(g)) {
        cons.push_back(g);
        continue;
      }
      if ((s[k].centre - s[l].centre).dot(s[k].centre - s[j].centre) < 0) {
        flat = true;  // k wins only on the circle itself: measure zero
        return {};
      }
      drop = drop || l < j;  // the same tie twice: the lower index keeps it
    }
    if (drop) continue;
    for (const KeptArc& a : kept_arcs(cons)) out.push_back({j, *c, a});
  }
  return out;
}

// Smallest c·d(t) over t ∈ [t0, t1] on circle q: at an end or at the stationary point.
double min_dot_on_arc(const Circle3& q, double t0, double t1, const Eigen::Vector3d& c) {
  const double base = c.dot(q.centre), A = q.radius * c.dot(q.e1), B = q.radius * c.dot(q.e2);
  auto at = [&](double t) { return base + A * std::cos(t) + B * std::sin(t); };
  double m = std::min(at(t0), at(t1));
  const double ts = std::atan2(B, A) + kPi;  // where A cos t + B sin t is least
  const double u = ts - 2 * kPi * std::floor((ts - t0) / (2 * kPi));
  if (u <= t1) m = std::min(m, at(u));
  return m;
}

// Region k exactly: candidates grow until every other subsphere loses to k by the margin on a cap
// that contains the region.
struct Region {
  std::vector<std::uint32_t> cand;
  std::vector<BoundaryArc> boundary;
  bool whole = false, empty = false;
};
Region region_of(const std::vector<Sphere>& s, const std::vector<bool>& dom, std::uint32_t k) {
  const std::size_t n = s.size();
  Region r;
  if (dom[k]) {
    r.empty = true;
    return r;
  }
  std::vector<std::pair<double, std::uint32_t>> near;
  for (std::uint32_t j = 0; j < n; ++j)
    if (j != k && !dom[j]) near.push_back({(s[j].centre - s[k].centre).squaredNorm(), j});
  const std::size_t seed = std::min(kSeedNeighbours, near.size());
  std::partial_sort(near.begin(), near.begin() + seed, near.end());
  for (std::size_t i = 0; i < seed; ++i) r.cand.push_back(near[i].second);
  std::sort(r.cand.begin(), r.cand.end());
  const Eigen::Vector3d probe = s[k].centre.norm() > 0 ? Eigen::Vector3d(s[k].centre.normalized()) : Eigen::Vector3d::UnitZ();
  for (;;) {
    bool flat = false;
    r.boundary = boundary_of(s, k, r.cand, flat);
    Eigen::Vector3d centre = probe;
    double radius = kPi;
    r.whole = r.empty = false;
    if (flat) {
      r.empty = true;
      return r;  // more constraints only shrink it
    }
    if (r.boundary.empty()) {
      // No boundary: the region (so far) is the whole sphere or nothing.
      if (!wins_all(s, k, r.cand, probe)) {
        r.empty = true;
        return r;  // more constraints only shrink it
      }
      r.whole = true;
    } else {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& b : r.boundary)
        for (double t : {b.arc.t0, 0.5 * (b.arc.t0 + b.arc.t1), b.arc.t1}) sum += b.circle.at(t);
      if (sum.norm() > 1e-9) centre = sum.normalized();
      double lo = 1;  // smallest centre·d on the boundary
      for (const auto& b : r.boundary) lo = std::min(lo, min_dot_on_arc(b.circle, b.arc.t0, b.arc.t1, centre));
      // The angle from the centre peaks on the boundary unless the region holds −centre.
      radius = wins_all(s, k, r.cand, -centre) ? kPi : std::acos(std::clamp(lo, -1.0, 1.0));
    }
    std::vector<std::uint32_t> add;
    for (std::uint32_t l = 0; l < n; ++l) {
      if (l == k || dom[l] || std::binary_search(r.cand.begin(), r.cand.end(), l)) continue;
      const Eigen::Vector3d w = s[k].centre - s[l].centre;
      const double wn = w.norm(), need = s[l].radius - s[k].radius + kCertifyMargin;
      double least;  // min of w·d over the cap
      if (!(wn > 0)) least = 0;
      else {
        const double alpha = std::acos(std::clamp(w.dot(centre) / wn, -1.0, 1.0));
        least = wn * std::cos(std::min(kPi, alpha + radius));
      }
      if (least < need) add.push_back(l);
    }
    if (add.empty()) return r;
    r.cand.insert(r.cand.end(), add.begin(), add.end());
    std::sort(r.cand.begin(), r.cand.end());
  }
}

// The directions from the point p into {d : w_i·d ≥ c_i for all i}: an interval of the frame's
// azimuth φ (directions cos φ b1 + sin φ b2 at p), the whole circle, or none. A constraint not
// tight at p either holds near p or empties the wedge; a tight one keeps the half-plane its
// gradient points into (or, with a gradient along p, nothing or everything, by its sign).
struct Wedge {
  bool full = false, empty = false;
  double from = 0, to = 0;
};
Wedge wedge_at(const Eigen::Vector3d& p, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2,
               const std::vector<std::pair<Eigen::Vector3d, double>>& cons) {
  Wedge wd;
  std::vector<double> ang;
  for (const auto& [w, c] : cons) {
    const double g = w.dot(p) - c, tol = 1e-12 * (1 + w.norm());
    if (g < -tol) {
      wd.empty = true;
      return wd;
    }
    if (g > tol) continue;
    const Eigen::Vector3d t = w - w.dot(p) * p;  // the gradient in the tangent plane
    if (!(t.norm() > 1e-12 * w.norm())) {
      if (w.dot(p) > 0) {  // w ∥ p: g = |w|(cos ε − 1) < 0 around p
        wd.empty = true;
        return wd;
      }
      continue;  // g = |w|(1 − cos ε) > 0 around p
    }
    ang.push_back(std::atan2(t.dot(b2), t.dot(b1)));
  }
  if (ang.empty()) {
    wd.full = true;
    return wd;
  }
  // Half-planes of half-width π/2 about each angle meet iff the angles lie within an arc < π.
  std::sort(ang.begin(), ang.end());
  double gap = ang.front() + 2 * kPi - ang.back();
  std::size_t after = 0;  // the angle that follows the largest gap
  for (std::size_t i = 1; i < ang.size(); ++i)
    if (ang[i] - ang[i - 1] > gap) gap = ang[i] - ang[i - 1], after = i;
  const double span = 2 * kPi - gap;
  if (!(span < kPi)) {
    wd.empty = true;
    return wd;
  }
  const double first = ang[after], last = first + span;
  wd.from = last - 0.5 * kPi;
  wd.to = first + 0.5 * kPi;
  return wd;
}

// The constraints of region k (k beats each candidate) in the form w·d ≥ c.
std::vector<std::pair<Eigen::Vector3d, double>> region_constraints(const std::vector<Sphere>& s, std::uint32_t k,
                                                                   const std::vector<std::uint32_t>& cand) {
  std::vector<std::pair<Eigen::Vector3d, double>> c;
  for (std::uint32_t l : cand) c.push_back({s[k].centre - s[l].centre, s[l].radius - s[k].radius});
  return c;
}

// The probability measure's weight along a meridian of the +z frame, dμ = w(θ) dθ dφ, and its
// integral from the pole: sin θ/4π (solid angle) or 1/2π² (the paper's angles).
struct MeasureW {
  bool paper;
  double w(double theta) const { return paper ? 1.0 / (2 * kPi * kPi) : std::sin(theta) / (4 * kPi); }
  double W(double theta) const { return paper ? theta / (2 * kPi * kPi) : (1 - std::cos(theta)) / (4 * kPi); }
};

// The integrand of the support statistics over the owner regions, in the +z frame.
// Layout: [0] probability, [1] solid angle (sr), [2] ∫ depth dμ, then the smooth extras.
struct OwnerIntegrand {
  static constexpr bool kSplitsArcs = false;
  const std::vector<Sphere>& s;
  MeasureW mw;
  const OwnerQuantities* extra;
  double budget = 1e-12;  // the whole-sphere term's share of the error budget
  struct Data {
    std::uint32_t k;
  };
  std::size_t width() const { return 3 + (extra ? extra->width : 0); }
  Data prepare(const Frame&, std::uint32_t k) const { return {k}; }
  void meridian(const Data& D, const Frame& F, const ArcPoint& a, double* g) const {
    meridian_at(D, F, a.theta, a.cphi, a.sphi, g);
  }
  void meridian_at(const Data& D, const Frame& F, double theta, double cphi, double sphi, double* g) const {
    const Eigen::Vector3d az = cphi * F.b1 + sphi * F.b2;
    const Sphere& S = s[D.k];
    g[0] = mw.W(theta);
    g[1] = 1 - std::cos(theta);
    // ∫₀^θ (1 − R_k − X_k·d) w dθ' with X_k·d = P cos θ' + Q sin θ'.
    const double P = S.centre.dot(F.pole), Q = S.centre.dot(az);
    const double xd = mw.paper ? (P * std::sin(theta) + Q * (1 - std::cos(theta))) / (2 * kPi * kPi)
                               : (P * 0.5 * std::sin(theta) * std::sin(theta) + Q * (0.5 * theta - 0.25 * std::sin(2 * theta))) /
                                     (4 * kPi);
    g[2] = (1 - S.radius) * g[0] - xd;
    if (!extra || !extra->width) return;
    std::fill(g + 3, g + 3 + extra->width, 0.0);
    const auto& L = patch::legendre10();
    thread_local std::vector<double> cuts, v;
    v.resize(extra->width);
    patch::meridian_pieces(F, 0.0, theta, cuts);
    for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
      for (std::size_t i = 0; i < L.x.size(); ++i) {
        const double h = cuts[q + 1] - cuts[q], th = cuts[q] + h * 0.5 * (L.x[i] + 1.0);
        const Eigen::Vector3d d = std::cos(th) * F.pole + std::sin(th) * az;
        extra->smooth(D.k, d, v.data());
        const double wt = 0.5 * h * L.w[i] * mw.w(th);
        for (std::size_t j = 0; j < extra->width; ++j) g[3 + j] += wt * v[j];
      }
  }
  void cuts(const Data&, const Frame&, const PatchArc&, std::vector<double>&) const {}
  // Green's whole-sphere term over the directions at −pole that enter the region: the full
  // meridians integrated over that azimuth range (adaptive: the extras are not zonal).
  void finish(const Data& D, const Frame& F, const Patch& P, double* sum, double* err) const {
    double from = 0, to = 2 * kPi;
    if (!P.antipole) {
      if (!(P.wedge_to > P.wedge_from)) return;
      from = P.wedge_from;
      to = P.wedge_to;
    }
    const std::size_t w = width();
    std::vector<double> work(4 * w);
    auto f = [&](double phi, double* v) { meridian_at(D, F, kPi, std::cos(phi), std::sin(phi), v); };
    patch::adaptive_gk(f, from, to, budget, 0, w, sum, err, work.data());
  }
};

// The bin of value c among `zb`'s levels, −1 outside them.
int bin_of(const ZonalBins& zb, double c) {
  const int nl = int(zb.levels.size());
  const int i = int(std::upper_bound(zb.levels.begin(), zb.levels.end(), c) - zb.levels.begin()) - 1;
  return i >= 0 && i + 1 < nl ? zb.bin[i] : -1;
}

// t in (t0, t1) where a·q(t) = L on circle q.
void level_crossings(const Circle3& q, double t0, double t1, const Eigen::Vector3d& a, double L, std::vector<double>& out) {
  arcs::trig_crossings(q.radius * a.dot(q.e1), q.radius * a.dot(q.e2), L - a.dot(q.centre), t0, t1, out);
}

// The probability of each zonal bin over all regions: each region ∩ band is bounded by pieces of
// the region's arcs and by arcs of the level circles a·d = L inside the region, on all of which
// the meridian integral of the measure is closed-form (W), so the sums are smooth line integrals.
// `prob[k]` gives each region's probability, for the regions on which the quantity is constant.
std::vector<double> zonal_probabilities(const SupportRegions& r, const MeasureW& mw, std::size_t nbins,
                                        const std::function<ZonalBins(std::uint32_t)>& bins_of,
                                        const std::vector<double>& prob, double tol) {
  const auto& s = r.particle.spheres;
  const std::size_t n = s.size();
  std::vector<std::vector<double>> per(n);
  std::size_t uses = 0;
  for (std::uint32_t k = 0; k < n; ++k) uses += r.integrable(k) ? std::max<std::size_t>(1, r.patches[k].arcs.size()) : 0;
  const double budget = tol / double(std::max<std::size_t>(1, uses));
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t kk) {
    const auto k = std::uint32_t(kk);
    if (!r.integrable(k)) return;
    std::vector<double>& p = per[k];
    p.assign(nbins, 0.0);
    const ZonalBins zb = bins_of(k);
    if (zb.axis.isZero()) {
      if (zb.constant_bin >= 0) p[zb.constant_bin] += prob[k];
      return;
    }
    const Frame F(r.patches[k]);
    const Eigen::Vector3d& a = zb.axis;
    double err = 0, work[4];  // err: the quadrature's own estimate, a sink (the budget bounds it)
    // ∫ W(θ(t)) φ'(t) dt along an arc of `q` in the patch frame, walked with sign.
    auto line = [&](const PatchArc& arc, double t0, double t1, double sign, double piece_tol) {
      double sum = 0;
      auto f = [&](double t, double* v) {
        const ArcPoint pt = patch::arc_point(F, arc, t);
        v[0] = pt.at_pole ? 0.0 : sign * mw.W(pt.theta) * pt.dphi;
      };
      patch::adaptive_gk(f, t0, t1, piece_tol, 0, 1, &sum, &err, work);
      return sum;
    };
    std::vector<double> cuts;
    for (std::uint32_t ai : r.patches[k].arcs) {
      const PatchArc& arc = r.arcs[ai];
      const double sign = arc.left == k ? 1.0 : -1.0;
      cuts.assign({arc.t0, arc.t1});
      for (double L : zb.levels) level_crossings(arc.circle, arc.t0, arc.t1, a, L, cuts);
      std::sort(cuts.begin(), cuts.end());
      for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        if (!(cuts[i + 1] > cuts[i])) continue;
        const int b = bin_of(zb, a.dot(arc.circle.at(0.5 * (cuts[i] + cuts[i + 1]))));
        if (b >= 0) p[b] += line(arc, cuts[i], cuts[i + 1], sign, budget * (cuts[i + 1] - cuts[i]) / (arc.t1 - arc.t0));
      }
    }
    // The level circles inside the region: the band above on their left, the one below on the right.
    std::vector<TrigConstraint> cons;
    for (std::size_t j = 0; j < zb.levels.size(); ++j) {
      const double L = zb.levels[j];
      if (!(std::abs(L) < 1)) continue;
      PatchArc lev;
      lev.circle = make_circle(L * a, a, std::sqrt(1 - L * L));
      cons.clear();
      for (std::uint32_t l : r.neighbours[k]) cons.push_back(beats(lev.circle, s[k], s[l], int(l)));
      const int above = j + 1 < zb.levels.size() ? zb.bin[j] : -1, below = j > 0 ? zb.bin[j - 1] : -1;
      if (above < 0 && below < 0) continue;
      for (const KeptArc& ka : kept_arcs(cons)) {
        lev.t0 = ka.t0;
        lev.t1 = ka.t1;
        const double I = line(lev, ka.t0, ka.t1, 1.0, budget);
        if (above >= 0) p[above] += I;
        if (below >= 0) p[below] -= I;
      }
    }
    // Green's whole-sphere term (∫ W(π) dφ = width/2π) for each band at −pole: the region's wedge
    // there, cut by the band's level circles when they pass through −pole.
    const Patch& P = r.patches[k];
    if (P.antipole || P.wedge_to > P.wedge_from) {
      const Eigen::Vector3d south = -F.pole;
      const double c0 = a.dot(south), tol = 1e-12;
      const auto region = region_constraints(s, k, r.neighbours[k]);
      for (std::size_t i = 0; i + 1 < zb.levels.size(); ++i) {
        if (zb.bin[i] < 0 || c0 < zb.levels[i] - tol || c0 > zb.levels[i + 1] + tol) continue;
        auto cons = region;
        cons.push_back({a, zb.levels[i]});
        cons.push_back({-a, -zb.levels[i + 1]});
        const Wedge wd = wedge_at(south, F.b1, F.b2, cons);
        if (wd.full) p[zb.bin[i]] += 1.0;
        else if (!wd.empty) p[zb.bin[i]] += (wd.to - wd.from) / (2 * kPi);
      }
    }
  });
  std::vector<double> total(nbins, 0.0);
  for (const auto& p : per)
    for (std::size_t b = 0; b < p.size(); ++b) total[b] += p[b];
  return total;
}

// The depth bins of region k: depth s = 1 − R_k − X_k·d, so the bin [e_b, e_{b+1}] is the band
// X̂_k·d ∈ [(1 − R_k − e_{b+1})/|X_k|, (1 − R_k − e_b)/|X_k|] (constant for a centred subsphere).
ZonalBins depth_bins(const Sphere& S, const std::vector<double>& edges) {
  ZonalBins z;
  const std::size_t B = edges.size() - 1;
  const double a = S.centre.norm();
  if (a > 0) {
    z.axis = S.centre / a;
    for (std::size_t b = edges.size(); b-- > 0;) z.levels.push_back((1 - S.radius - edges[b]) / a);
    for (std::size_t b = B; b-- > 0;) z.bin.push_back(int(b));
  } else {
    const double depth = 1 - S.radius;
    if (depth >= edges.front() && depth <= edges.back())
      z.constant_bin = bin_index(edges, depth);
  }
  return z;
}

}  // namespace

SupportPoint support_point(const Particle& p, const Eigen::Vector3d& d) { return support_of(p, d); }

void support_owners(const Particle& p, const DirectionSampler& sampler, std::uint64_t first, std::span<std::uint32_t> owner,
                    std::span<double> h) {
  if (owner.size() != h.size()) throw std::logic_error("support_owners: span sizes differ");
  tbb::parallel_for(std::size_t(0), owner.size(), [&](std::size_t i) {
    const SupportPoint s = support_of(p, sampler(first + i));
    owner[i] = s.owner;
    h[i] = s.h;
  });
}

SupportRegions support_regions(const Particle& p_in) {
  SupportRegions out;
  out.particle = normalised(p_in);
  const auto& s = out.particle.spheres;
  const std::size_t n = s.size();
  // A ball inside another's (R_j − R_k ≥ |X_j − X_k|) never owns: the same rule, near-duplicates
  // included, as the outer surface's buried subspheres.
  const std::vector<bool> dom = buried_spheres(s);
  std::vector<Region> regions(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t k) { regions[k] = region_of(s, dom, std::uint32_t(k)); });
  out.neighbours.resize(n);
  out.patches.resize(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    out.dominated += dom[k];
    out.neighbours[k] = regions[k].cand;
    Patch& P = out.patches[k];
    P.centre = Eigen::Vector3d::Zero();
    P.radius = 1;
    P.pole = Eigen::Vector3d::UnitZ();
    P.state = dom[k] ? PatchState::Buried : PatchState::Covered;
  }
  // Each region keeps its own copy of its boundary arcs (left = k, right = the subsphere tying
  // across): a tie seen twice (coincident circles) is then still the region's own, and the two
  // sides of an arc are integrated each from its own region, as they would be from a shared one.
  std::map<std::array<std::uint32_t, 4>, int> vertex_ids;
  auto vertex = [&](std::uint32_t k, std::uint32_t j, int id, const Eigen::Vector3d& approx) {
    if (id == kNoBreak || id < 0) return -1;
    std::array<std::uint32_t, 3> t{k, j, std::uint32_t(id)};
    std::sort(t.begin(), t.end());
    // The two directions where all three tie: the unit sphere on two tie planes.
    auto plane = [&](std::uint32_t a, std::uint32_t b, Eigen::Vector3d& nrm) {
      const Eigen::Vector3d w = s[a].centre - s[b].centre;
      nrm = w.normalized();
      return (s[b].radius - s[a].radius) / w.norm();
    };
    Eigen::Vector3d n1, n2, pts[2];
    const double c1 = plane(t[0], t[1], n1), c2 = plane(t[0], t[2], n2);
    if (sphere_two_planes(Sphere{Eigen::Vector3d::Zero(), 1.0}, n1, c1, n2, c2, pts) == 0) pts[0] = pts[1] = approx;
    const std::uint32_t which = (pts[0] - approx).squaredNorm() <= (pts[1] - approx).squaredNorm() ? 0 : 1;
    const std::array<std::uint32_t, 4> key{t[0], t[1], t[2], which};
    if (const auto it = vertex_ids.find(key); it != vertex_ids.end()) return it->second;
    const int v = int(out.vertices.size());
    out.vertices.push_back({pts[which], {t[0], t[1], t[2]}});
    vertex_ids.emplace(key, v);
    return v;
  };
  for (std::uint32_t k = 0; k < n; ++k)
    for (const BoundaryArc& b : regions[k].boundary) {
      PatchArc a;
      a.circle = b.circle;
      a.t0 = b.arc.t0;
      a.t1 = b.arc.t1;
      a.left = k;
      a.right = b.j;
      a.kind = ArcKind::Crease;
      a.v0 = vertex(k, b.j, b.arc.id0, b.circle.at(b.arc.t0));
      a.v1 = vertex(k, b.j, b.arc.id1, b.circle.at(b.arc.t1));
      out.arcs.push_back(a);
    }
  for (std::uint32_t a = 0; a < out.arcs.size(); ++a) out.patches[out.arcs[a].left].arcs.push_back(a);
  for (std::uint32_t k = 0; k < n; ++k) {
    if (dom[k]) continue;
    if (!out.patches[k].arcs.empty()) out.patches[k].state = PatchState::Bounded;
    else if (regions[k].whole) out.patches[k].state = PatchState::Whole;
  }
  // Green's whole-sphere term needs the directions at −z inside each region: all, none, or the
  // wedge a boundary through −z leaves (a tie circle through −z, a vertex at −z).
  for (std::uint32_t k = 0; k < n; ++k) {
    if (!out.integrable(k)) continue;
    Patch& P = out.patches[k];
    const patch::Frame F(P);
    const Wedge wd = wedge_at(-P.pole, F.b1, F.b2, region_constraints(s, k, out.neighbours[k]));
    P.antipole = wd.full;
    if (!wd.full && !wd.empty) {
      P.wedge_from = wd.from;
      P.wedge_to = wd.to;
    }
  }
  return out;
}

bool owns(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& d) {
  if (s.patches[k].state == PatchState::Buried) return false;
  return wins_all(s.particle.spheres, k, s.neighbours[k], d);
}

std::pair<double, double> axis_range(const SupportRegions& s, std::uint32_t k, const Eigen::Vector3d& a) {
  double lo = 1, hi = -1;
  if (owns(s, k, a)) hi = 1;
  if (owns(s, k, -a)) lo = -1;
  for (std::uint32_t ai : s.patches[k].arcs) {
    const PatchArc& arc = s.arcs[ai];
    lo = std::min(lo, min_dot_on_arc(arc.circle, arc.t0, arc.t1, a));
    hi = std::max(hi, -min_dot_on_arc(arc.circle, arc.t0, arc.t1, -a));
  }
  return {lo, hi};
}

namespace {

// The deepest support depth 1 − min h: at −X̂_k inside region k, or the least of h_k along an arc.
double deepest_support(const SupportRegions& r) {
  const auto& s = r.particle.spheres;
  double h_min = std::numeric_limits<double>::infinity();
  for (std::uint32_t k = 0; k < s.size(); ++k) {
    if (!r.integrable(k)) continue;
    const double a = s[k].centre.norm();
    if (!(a > 0)) h_min = std::min(h_min, s[k].radius);
    else if (owns(r, k, -s[k].centre / a)) h_min = std::min(h_min, s[k].radius - a);
  }
  for (const PatchArc& arc : r.arcs) {
    const Sphere& k = s[arc.left];
    h_min = std::min(h_min, k.radius + min_dot_on_arc(arc.circle, arc.t0, arc.t1, k.centre));
  }
  return 1 - h_min;
}

patch::PatchSums integrate(const SupportRegions& r, OwnerIntegrand in, double tol,
                           std::vector<patch::PatchSums>* per = nullptr) {
  std::size_t uses = 0;
  for (std::uint32_t k = 0; k < r.patches.size(); ++k)
    uses += r.integrable(k) ? std::max<std::size_t>(1, r.patches[k].arcs.size()) : 0;
  in.budget = tol / double(std::max<std::size_t>(1, uses));  // the whole-sphere term's share
  return patch::integrate_patches(r, in, tol, per);
}

// Median of the support depth (bracketed_median, as for the radial depth).
double support_median(const SupportRegions& r, const MeasureW& mw, const std::vector<double>& prob, double total,
                      double lo, double hi, double tol) {
  return bracketed_median(total, lo, hi, [&](const std::vector<double>& edges, int) {
    return zonal_probabilities(
        r, mw, edges.size() - 1, [&](std::uint32_t k) { return depth_bins(r.particle.spheres[k], edges); }, prob, tol);
  });
}

void check(const SupportOptions& o) {
  require(o.bins >= 1, "SupportOptions", "bins", "must be >= 1");
  require(o.tol > 0, "SupportOptions", "tol", "must be > 0");
}

}  // namespace

SupportStatistics support_statistics(const SupportRegions& r, const SupportOptions& o, const OwnerQuantities& extra) {
  check(o);
  const auto& s = r.particle.spheres;
  const MeasureW mw{o.measure == Measure::PaperAngles};
  SupportStatistics st;
  st.measure = o.measure;
  st.arcs = r.arcs.size();
  st.vertices = r.vertices.size();
  double reach = 0;
  for (const auto& sp : s) reach = std::max(reach, sp.centre.norm() + sp.radius);
  st.depth_min = 1 - reach;
  st.depth_max = deepest_support(r);
  const EqualBins bins(std::min(0.0, st.depth_min), st.depth_max, std::size_t(o.bins));
  st.depth_edges = bins.edges;
  const double lo = bins.lo, hi = bins.hi;
  const OwnerIntegrand in{s, mw, extra.width ? &extra : nullptr};
  std::vector<patch::PatchSums> per;
  const patch::PatchSums all = integrate(r, in, o.tol, &per);
  const std::vector<double>& total = all.sum;
  st.error = all.err[0];
  std::vector<double> prob(s.size(), 0.0);
  for (std::uint32_t k = 0; k < s.size(); ++k) {
    if (per[k].sum.empty()) continue;
    prob[k] = per[k].sum[0];
    if (per[k].sum[1] > kOwnerFloor) st.owners.push_back({k, s[k].radius, per[k].sum[1], per[k].sum[0]});
  }
  st.probability_total = total[0];
  st.solid_angle_total = total[1];
  st.depth_mean = total[2] / total[0];
  st.depth_p = zonal_probabilities(r, mw, std::size_t(o.bins), [&](std::uint32_t k) { return depth_bins(s[k], st.depth_edges); },
                                   prob, o.tol);
  // The bins cover every depth, so the deepest is the complement: its top edge is the deepest
  // support, which a tie circle can realise exactly (a centred subsphere's region).
  double rest = total[0];
  for (std::size_t b = 0; b + 1 < st.depth_p.size(); ++b) rest -= st.depth_p[b];
  st.depth_p.back() = rest;
  for (double& p : st.depth_p) p /= total[0];
  for (const auto& w : st.owners) st.radius_mean += w.radius * w.probability / total[0];
  if (extra.width) st.smooth.assign(total.begin() + 3, total.begin() + 3 + extra.width);
  if (extra.bins) {
    st.zonal_p = zonal_probabilities(r, mw, extra.bins, extra.zonal, prob, o.tol);
    for (double& p : st.zonal_p) p /= total[0];
  }
  st.depth_median = support_median(r, mw, prob, total[0], lo - 1e-12, hi + 1e-12, o.tol);
  return st;
}

SupportStatistics sampled_support_statistics(const Particle& p_in, const SupportOptions& o, std::uint64_t count,
                                             const OwnerQuantities& extra, std::optional<std::uint64_t> seed) {
  check(o);
  require(count >= 1, "sampled_support_statistics", "count", "must be >= 1");
  const Particle p = normalised(p_in);
  const DirectionSampler sampler{count, o.measure, seed.has_value(), seed.value_or(0)};
  std::vector<std::uint32_t> owner(count);
  std::vector<double> h(count);
  support_owners(p, sampler, 0, owner, h);
  SupportStatistics st;
  st.measure = o.measure;
  double reach = 0;
  for (const auto& sp : p.spheres) reach = std::max(reach, sp.centre.norm() + sp.radius);
  st.depth_min = 1 - reach;
  std::vector<double> depth(count);
  std::vector<std::uint64_t> hits(p.spheres.size(), 0);
  double sum = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    depth[i] = 1 - h[i];
    sum += depth[i];
    st.depth_max = std::max(st.depth_max, depth[i]);
    hits[owner[i]]++;
  }
  st.depth_mean = sum / double(count);
  const EqualBins bins(std::min(0.0, st.depth_min), st.depth_max, std::size_t(o.bins));
  st.depth_edges = bins.edges;
  const double lo = bins.lo, hi = bins.hi;
  st.depth_p.assign(o.bins, 0.0);
  for (double d : depth) st.depth_p[std::clamp(int((d - lo) / (hi - lo) * o.bins), 0, o.bins - 1)] += 1.0 / double(count);
  // depth is not needed in order after this: select the median in place (no copy).
  std::nth_element(depth.begin(), depth.begin() + count / 2, depth.end());
  st.depth_median = depth[count / 2];
  for (std::uint32_t k = 0; k < p.spheres.size(); ++k)
    if (hits[k]) {
      const double prob = double(hits[k]) / double(count);
      st.owners.push_back({k, p.spheres[k].radius, o.measure == Measure::SolidAngle ? 4 * kPi * prob : NAN, prob});
      st.radius_mean += p.spheres[k].radius * prob;
      st.probability_total += prob;
    }
  st.solid_angle_total = o.measure == Measure::SolidAngle ? 4 * kPi * st.probability_total : NAN;
  if (extra.width || extra.bins) {
    st.smooth.assign(extra.width, 0.0);
    st.zonal_p.assign(extra.bins, 0.0);
    std::vector<double> v(extra.width);
    std::vector<ZonalBins> zb(p.spheres.size());
    if (extra.bins)
      for (std::uint32_t k = 0; k < p.spheres.size(); ++k)
        if (hits[k]) zb[k] = extra.zonal(k);
    for (std::uint64_t i = 0; i < count; ++i) {
      const Eigen::Vector3d d = sampler(i);
      if (extra.width) {
        extra.smooth(owner[i], d, v.data());
        for (std::size_t j = 0; j < extra.width; ++j) st.smooth[j] += v[j] / double(count);
      }
      if (extra.bins) {
        const ZonalBins& z = zb[owner[i]];
        int b = z.constant_bin;
        if (!z.axis.isZero()) {
          const double c = z.axis.dot(d);
          const int j = int(std::upper_bound(z.levels.begin(), z.levels.end(), c) - z.levels.begin()) - 1;
          b = j >= 0 && j + 1 < int(z.levels.size()) ? z.bin[j] : -1;
        }
        if (b >= 0) st.zonal_p[b] += 1.0 / double(count);
      }
    }
  }
  return st;
}

}  // namespace qsphere
