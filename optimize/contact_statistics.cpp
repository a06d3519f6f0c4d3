// Support statistics with single-contact predictions. Geometry /R, impacts SI. Thread-safety:
// pure functions (TBB inside, deterministic reductions).
#include "optimize/contact_statistics.hpp"
#include "geometry/base/histogram.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/single_contact.hpp"
#include "geometry/base/error.hpp"

namespace qsphere::optimize {

namespace {

// The single-contact view of one scene: the body, the subspheres in the engine's frame, and the
// factor from particle units (R = 1) to metres.
struct Model {
  const dem::ImpactOptions& o;
  dem::ContactBody body;
  double scale;
  Model(const Particle& p, const dem::ImpactOptions& engine) : o(engine), body(dem::contact_body(engine)) {
    require(engine.spheres.size() == p.spheres.size(), "contact statistics", "spheres",
            "the engine's subspheres must be the particle's, in the same order");
    scale = engine.spheres.front().radius / p.spheres.front().radius;
  }
  dem::SingleContact at(std::uint32_t k, const Eigen::Vector3d& d) const {
    return dem::single_contact(body, o.spheres[k].radius, o.spheres[k].centre, d);
  }
  bool zonal() const { return o.effects.rotation != dem::Rotation::full; }
  // F_max (or T_c) through k as a function of c = r̂_k·d (isotropic or no rotation: m_eff
  // depends on |r×d| only); both grow with c², through m_eff.
  double value_of_c(std::uint32_t k, double c, ContactQuantity q = ContactQuantity::f_max) const {
    const Eigen::Vector3d r = o.spheres[k].centre;
    const double rn = r.norm();
    Eigen::Vector3d d = Eigen::Vector3d::UnitZ();
    if (rn > 0) {
      const Eigen::Vector3d a = r / rn, e = a.unitOrthogonal();
      d = c * a + std::sqrt(std::max(0.0, 1 - c * c)) * e;
    }
    const dem::SingleContact s = at(k, d);
    return q == ContactQuantity::f_max ? s.f_max : s.t_contact;
  }
  double f_of_c(std::uint32_t k, double c) const { return value_of_c(k, c); }
};


// The bins of quantity q on region k as intervals of c = r̂_k·d: q grows with c², so each edge is
// crossed at c = ±√(c²(q)), found by bisection on the monotone q(|c|).
// With `regions`, only the edges crossed inside region k (its range of |c|) become levels: the
// others bound no part of it.
ZonalBins zonal_bins(const Model& m, std::uint32_t k, const std::vector<double>& edges,
                     ContactQuantity q = ContactQuantity::f_max, const SupportRegions* regions = nullptr) {
  ZonalBins z;
  const Eigen::Vector3d r = m.o.spheres[k].centre;
  if (!(r.norm() > 0) || m.o.effects.rotation == dem::Rotation::none) {
    z.constant_bin = bin_index(edges, m.value_of_c(k, 1.0, q));
    return z;
  }
  z.axis = r.normalized();
  double c_lo = 0, c_hi = 1;  // the range of |c| searched
  if (regions) {
    const auto [lo, hi] = axis_range(*regions, k, z.axis);
    c_hi = std::min(1.0, std::max(std::abs(lo), std::abs(hi)));
    c_lo = std::min(c_hi, lo < 0 && hi > 0 ? 0.0 : std::min(std::abs(lo), std::abs(hi)));  // |lo|, |hi| may round past 1
  }
  const double f0 = m.value_of_c(k, c_lo, q), f1 = m.value_of_c(k, c_hi, q);
  std::vector<double> levels{-1.0, 1.0};
  for (double e : edges) {
    if (!(e > f0 && e < f1)) continue;
    double lo = c_lo, hi = c_hi;  // q(lo) < e ≤ q(hi) on |c|
    for (int i = 0; i < 100 && hi - lo > 1e-16; ++i) {
      const double mid = 0.5 * (lo + hi);
      (m.value_of_c(k, mid, q) < e ? lo : hi) = mid;
    }
    levels.push_back(-0.5 * (lo + hi));
    levels.push_back(0.5 * (lo + hi));
  }
  std::sort(levels.begin(), levels.end());
  z.levels = levels;
  // Each interval's bin at a |c| the region reaches: no edge is crossed between it and the
  // interval's part of the region (levels are symmetric, ±|c| give the same value).
  for (std::size_t i = 0; i + 1 < levels.size(); ++i)
    z.bin.push_back(bin_index(edges, m.value_of_c(k, std::clamp(std::abs(0.5 * (levels[i] + levels[i + 1])), c_lo, c_hi), q)));
  return z;
}


// F_max and t_contact with their squares, integrated over each owner's region.
OwnerQuantities moment_quantities(const Model& m) {
  OwnerQuantities q;
  q.width = 4;  // F, F², T, T²
  q.smooth = [&m](std::uint32_t k, const Eigen::Vector3d& d, double* v) {
    const dem::SingleContact c = m.at(k, d);
    v[0] = c.f_max;
    v[1] = c.f_max * c.f_max;
    v[2] = c.t_contact;
    v[3] = c.t_contact * c.t_contact;
  };
  return q;
}

// Means and standard deviations from moment_quantities' integrals over a total measure `tot`.
void set_moments(const std::vector<double>& sm, double tot, ContactStatistics& out) {
  out.f_max_mean = sm[0] / tot;
  out.f_max_std = std::sqrt(std::max(0.0, sm[1] / tot - out.f_max_mean * out.f_max_mean));
  out.t_contact_mean = sm[2] / tot;
  out.t_contact_std = std::sqrt(std::max(0.0, sm[3] / tot - out.t_contact_mean * out.t_contact_mean));
}

void radius_histogram(const SupportStatistics& s, int bins, ContactStatistics& out) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& w : s.owners) lo = std::min(lo, w.radius), hi = std::max(hi, w.radius);
  out.radius_edges = equal_edges(lo, hi, std::size_t(bins));
  out.radius_p.assign(bins, 0.0);
  for (const auto& w : s.owners) {
    const int b = bin_index(out.radius_edges, w.radius);
    if (b >= 0) out.radius_p[b] += w.probability / s.probability_total;
  }
}

// The multi-contact fraction and (when `f_edges` is given) the F_max histogram on `count`
// directions of the measure's lattice.
void sample(const Particle& p, const Model& m, Measure measure, std::uint64_t count, ContactStatistics& out,
            const std::vector<double>* f_edges, std::optional<std::uint64_t> seed = std::nullopt) {
  const DirectionSampler sampler{count, measure, seed.has_value(), seed.value_or(0)};
  struct Acc {
    std::uint64_t multi = 0;
    std::vector<double> f;
  };
  const std::size_t B = f_edges ? f_edges->size() - 1 : 0;
  const Acc acc = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::uint64_t>(0, count, 4096), Acc{0, std::vector<double>(B, 0.0)},
      [&](const tbb::blocked_range<std::uint64_t>& r, Acc a) {
        for (std::uint64_t i = r.begin(); i < r.end(); ++i) {
          const Eigen::Vector3d d = sampler(i);
          a.multi += multi_contact_at(p, m.o, m.body, d, m.scale);
          if (f_edges) {
            const int b = bin_index(*f_edges, m.at(support_point(p, d).owner, d).f_max);
            if (b >= 0) a.f[b] += 1.0 / double(count);
          }
        }
        return a;
      },
      [](Acc a, const Acc& b) {
        a.multi += b.multi;
        for (std::size_t i = 0; i < a.f.size(); ++i) a.f[i] += b.f[i];
        return a;
      });
  out.multi_contact_probability = double(acc.multi) / double(count);
  out.multi_contact_directions = count;
  if (f_edges) out.f_max_p = acc.f;
}

}  // namespace

bool multi_contact_at(const Particle& p, const dem::ImpactOptions& engine, const dem::ContactBody& body,
                      const Eigen::Vector3d& d, double scale) {
  const SupportPoint s = support_point(p, d);
  const std::uint32_t k = s.owner;
  const dem::SingleContact c = dem::single_contact(body, engine.spheres[k].radius, engine.spheres[k].centre, d);
  double reach = 0;  // in the engine's unit, as its centres
  for (const auto& e : engine.spheres) reach = std::max(reach, e.centre.norm());
  return dem::second_contact_predicted(
      body, c, k, std::uint32_t(p.spheres.size()), [&](std::uint32_t j) -> const Eigen::Vector3d& { return engine.spheres[j].centre; },
      [&](std::uint32_t j) { return (s.h - (p.spheres[j].centre.dot(d) + p.spheres[j].radius)) * scale; }, d, reach);
}

ContactStatistics contact_statistics(const SupportRegions& regions, const dem::ImpactOptions& engine,
                                     const ContactStatisticsOptions& o) {
  const Model m(regions.particle, engine);
  ContactStatistics out;
  // F_max's range: over each region, r̂_k·d spans an interval, and F is monotone in its square.
  double f_lo = std::numeric_limits<double>::infinity(), f_hi = -f_lo;
  for (std::uint32_t k = 0; k < regions.patches.size() && m.zonal(); ++k) {
    if (!regions.integrable(k)) continue;
    const Eigen::Vector3d r = engine.spheres[k].centre;
    double c2_lo = 1, c2_hi = 1;
    if (r.norm() > 0) {
      const auto [lo, hi] = axis_range(regions, k, r.normalized());
      c2_hi = std::max(lo * lo, hi * hi);
      c2_lo = lo < 0 && hi > 0 ? 0.0 : std::min(lo * lo, hi * hi);
    }
    f_lo = std::min(f_lo, m.f_of_c(k, std::sqrt(c2_lo)));
    f_hi = std::max(f_hi, m.f_of_c(k, std::sqrt(c2_hi)));
  }
  if (!m.zonal()) {  // the full tensor: F is not zonal, its range is taken from the lattice
    const DirectionSampler sampler{o.multi_contact_directions, o.measure, false, 0};
    for (std::uint64_t i = 0; i < o.multi_contact_directions; ++i) {
      const Eigen::Vector3d d = sampler(i);
      const double f = m.at(support_point(regions.particle, d).owner, d).f_max;
      f_lo = std::min(f_lo, f);
      f_hi = std::max(f_hi, f);
    }
  }
  out.f_max_edges = equal_edges(f_lo, f_hi, std::size_t(o.bins));
  OwnerQuantities q = moment_quantities(m);
  if (m.zonal()) {
    q.bins = std::size_t(o.bins);
    q.zonal = [&](std::uint32_t k) { return zonal_bins(m, k, out.f_max_edges); };
  }
  SupportOptions so;
  so.measure = o.measure;
  so.bins = o.bins;
  so.tol = o.tol;
  out.support = support_statistics(regions, so, q);
  set_moments(out.support.smooth, out.support.probability_total, out);
  out.f_max_histogram_exact = m.zonal();
  if (m.zonal()) out.f_max_p = out.support.zonal_p;
  radius_histogram(out.support, o.bins, out);
  sample(regions.particle, m, o.measure, o.multi_contact_directions, out, m.zonal() ? nullptr : &out.f_max_edges);
  return out;
}

std::vector<double> contact_distribution(const SupportRegions& regions, const dem::ImpactOptions& engine, ContactQuantity q,
                                         const std::vector<double>& edges, const ContactStatisticsOptions& o) {
  require(edges.size() >= 2 && std::is_sorted(edges.begin(), edges.end()), "contact distribution", "edges",
          "at least two ascending bin edges");
  const Model m(regions.particle, engine);
  const std::size_t B = edges.size() - 1;
  if (m.zonal()) {
    OwnerQuantities oq;
    oq.bins = B;
    oq.zonal = [&](std::uint32_t k) { return zonal_bins(m, k, edges, q, &regions); };
    SupportOptions so;
    so.measure = o.measure;
    so.bins = 1;
    so.tol = o.tol;
    return support_statistics(regions, so, oq).zonal_p;
  }
  const DirectionSampler sampler{o.multi_contact_directions, o.measure, false, 0};
  std::vector<double> p(B, 0.0);
  for (std::uint64_t i = 0; i < o.multi_contact_directions; ++i) {
    const Eigen::Vector3d d = sampler(i);
    const dem::SingleContact c = m.at(support_point(regions.particle, d).owner, d);
    const int b = bin_index(edges, q == ContactQuantity::f_max ? c.f_max : c.t_contact);
    if (b >= 0) p[b] += 1.0 / double(o.multi_contact_directions);
  }
  return p;
}

ContactStatistics sampled_contact_statistics(const Particle& p, const dem::ImpactOptions& engine,
                                             const ContactStatisticsOptions& o, std::uint64_t count,
                                             std::optional<std::uint64_t> seed) {
  const Model m(p, engine);
  ContactStatistics out;
  OwnerQuantities q = moment_quantities(m);
  SupportOptions so;
  so.measure = o.measure;
  so.bins = o.bins;
  out.support = sampled_support_statistics(p, so, count, q, seed);
  set_moments(out.support.smooth, 1.0, out);  // sampled sums are already means
  // F_max's sampled range, then its histogram on the same directions.
  double f_lo = std::numeric_limits<double>::infinity(), f_hi = -f_lo;
  const DirectionSampler sampler{count, o.measure, seed.has_value(), seed.value_or(0)};
  for (std::uint64_t i = 0; i < count; ++i) {
    const Eigen::Vector3d d = sampler(i);
    const double f = m.at(support_point(p, d).owner, d).f_max;
    f_lo = std::min(f_lo, f);
    f_hi = std::max(f_hi, f);
  }
  out.f_max_edges = equal_edges(f_lo, f_hi, std::size_t(o.bins));
  out.f_max_histogram_exact = false;
  radius_histogram(out.support, o.bins, out);
  sample(p, m, o.measure, count, out, &out.f_max_edges, seed);
  return out;
}

}  // namespace qsphere::optimize
