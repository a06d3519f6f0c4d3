// The exact statistics of the support over its owner regions (support.hpp). Region k is built from the
// ties with its candidate neighbours (kept arcs of the tie circles, as the outer surface keeps its
// creases), certified against every other subsphere by a bounding cap, then integrated in the
// frame with pole +z, where both measures have closed-form meridian integrals: W(θ) = (1 − cos θ)/4π
// (solid angle) and θ/2π² (the paper's angles); a zonal band is bounded by pieces of the region's
// arcs and arcs of its level circles, on which W holds too. A boundary through −z is handled by
// the wedge it leaves there.
// Normalised units (R = 1). Thread-safety: pure functions.
#include "geometry/statistics/support_statistics.hpp"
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
#include "geometry/statistics/support_ties.hpp"

namespace qsphere {

namespace {

using namespace support_ties;  // the names both halves of the support use

// Regions below this solid angle (sr) count as ties of measure zero, not owners.
constexpr double kOwnerFloor = 1e-14;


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

