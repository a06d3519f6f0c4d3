// Depth statistics by sampling. Depths /R. Thread-safety: pure function; reductions run serially
// in index order with compensated sums, so results are independent of the thread count.
#include "geometry/statistics/depth_profile.hpp"
#include "geometry/base/histogram.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "geometry/rays/deepest_point.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"

namespace qsphere {

namespace {

// Neumaier's compensated sum: 1e7 terms of similar size lose no more than a few ulps.
struct Sum {
  double s = 0, c = 0;
  void add(double x) {
    const double t = s + x;
    c += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
    s = t;
  }
  double value() const { return s + c; }
};

}  // namespace

DepthProfile depth_profile(const RayCaster& caster, const ProfileOptions& o) {
  require(o.rays >= 1, "ProfileOptions", "rays", "must be >= 1");
  require(o.rays <= kMaxProfileRays, "ProfileOptions", "rays",
          "at most " + std::to_string(kMaxProfileRays) + " (8 bytes per ray are kept for the median)");
  require(o.bins >= 1, "ProfileOptions", "bins", "must be >= 1");
  if (o.range)
    require(std::isfinite(o.range->first) && std::isfinite(o.range->second) && o.range->first < o.range->second,
            "ProfileOptions", "range", "must be finite with lo < hi");
  const Particle& part = caster.particle();
  // The exact deepest point below refuses past this bound: say so before casting any ray.
  require_overlap_bound(part.spheres, "particle");
  const double R = part.enveloping_radius;
  const DirectionSampler sampler{o.rays, o.measure, o.random, o.seed};

  std::vector<double> z(o.rays);
  constexpr std::uint64_t chunk = 1u << 20;
  for (std::uint64_t first = 0; first < o.rays; first += chunk) {
    const std::uint64_t n = std::min(chunk, o.rays - first);
    caster.cast(sampler, first, std::span<double>(z.data() + first, n));
    if (o.progress) o.progress(first + n, o.rays);
  }

  DepthProfile r;
  r.rays = o.rays;
  Sum sum;
  double zmax_s = -INFINITY;
  std::uint64_t zmax_i = 0, valid = 0;
  for (std::uint64_t i = 0; i < o.rays; ++i) {
    if (std::isnan(z[i])) { ++r.holes; continue; }
    z[i] = (R - z[i]) / R;
    z[valid] = z[i];  // compact the valid depths to the front, order kept
    sum.add(z[valid]);
    if (z[valid] > zmax_s) { zmax_s = z[valid]; zmax_i = i; }
    ++valid;
  }
  z.resize(valid);
  r.hole_fraction = double(r.holes) / double(o.rays);
  r.z_min = (R - outer_reach(part)) / R;
  if (valid == 0) {
    const double nan = std::nan("");
    r.z_mean = r.z_median = r.z_std = r.z_max = r.z_max_sampled = nan;
    r.iso = {nan, nan, nan, nan, nan, nan, nan};
    return r;
  }
  r.z_mean = sum.value() / double(valid);
  r.z_max_sampled = zmax_s;
  r.deepest_direction = sampler(zmax_i);
  const DeepestPoint dp = deepest_point(caster);  // refuses beyond kMaxOverlappingPairs (checked before the rays too)
  r.z_max = zmax_s;
  if (dp.z / R > zmax_s) {
    r.z_max = dp.z / R;
    r.deepest_direction = dp.direction;
  }

  Sum s1, s2, s3, s4;
  for (double v : z) {
    const double eta = r.z_mean - v;
    const double e2 = eta * eta;
    s1.add(std::abs(eta));
    s2.add(e2);
    s3.add(e2 * eta);
    s4.add(e2 * e2);
  }
  const double nv = double(valid);
  r.z_std = std::sqrt(s2.value() / nv);
  Iso25178& iso = r.iso;
  iso.Sa = s1.value() / nv;
  iso.Sq = r.z_std;
  // Skewness and kurtosis are undefined for a surface without relief (Sq = 0).
  iso.Ssk = iso.Sq > 0 ? s3.value() / nv / (iso.Sq * iso.Sq * iso.Sq) : std::nan("");
  iso.Sku = iso.Sq > 0 ? s4.value() / nv / (iso.Sq * iso.Sq * iso.Sq * iso.Sq) : std::nan("");
  iso.Sp = r.z_mean - r.z_min;
  iso.Sv = r.z_max - r.z_mean;
  iso.Sz = iso.Sp + iso.Sv;

  // z may dip below 0 by the 1e-12 R envelope tolerance: such depths belong to the first bin.
  const double lo = o.range ? o.range->first : std::min(0.0, r.z_min);
  const double hi = o.range ? o.range->second : r.z_max;  // a perfect sphere: one degenerate bin
  const int B = o.bins;
  const EqualBins bins(lo, hi, std::size_t(B));
  r.edges = bins.edges;
  std::vector<std::uint64_t> count(B, 0);
  for (double v : z) {
    const int j = bins.bin(v);
    if (j < 0) ++r.outside_range;
    else count[j]++;
  }
  r.p.resize(B);
  for (int j = 0; j < B; ++j) r.p[j] = double(count[j]) / nv;

  const std::size_t mid = z.size() / 2;
  std::nth_element(z.begin(), z.begin() + mid, z.end());
  r.z_median = z[mid];
  if (z.size() % 2 == 0) r.z_median = 0.5 * (r.z_median + *std::max_element(z.begin(), z.begin() + mid));
  return r;
}

DepthProfile depth_profile(const ParticleGeometry& g, const ProfileOptions& o) {
  try {
    return depth_profile(g.caster(), o);
  } catch (const GeometryError& e) {  // the deepest point knows no file: name this particle's
    throw GeometryError(g.source(), e.rule());
  }
}

DepthProfile depth_profile(const Particle& p, const ProfileOptions& o) {
  return depth_profile(RayCaster(p), o);
}

}  // namespace qsphere
