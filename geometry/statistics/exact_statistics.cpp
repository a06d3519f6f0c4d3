// Exact depth statistics: the band integrands of the patch integrator (patch_integral.hpp) over
// the radial outer surface, beside the smooth ones (smooth_integrand.hpp). On the patch of subsphere k the pole is X̂_k,
// so |p| and z depend on θ alone: depth bands are latitude bands, integrated exactly by splitting
// the meridian integral at their edges. Normalised units inside (R = 1). Thread-safety: pure
// functions.
#include "geometry/statistics/exact_statistics.hpp"
#include "geometry/base/bracketed_median.hpp"
#include "geometry/base/histogram.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/rays/deepest_point.hpp"
#include "geometry/base/error.hpp"
#include "geometry/arrangement/patch_integral.hpp"
#include "geometry/arrangement/sphere_neighbours.hpp"
#include "geometry/statistics/smooth_integrand.hpp"

namespace qsphere {

namespace {

using patch::ArcPoint;
using patch::Frame;
using patch::kPi;
using namespace smooth_terms;


// θ-only integrands split at latitude breakpoints (depth-band edges and the two z_mean).
// Per measure m (0 solid angle, 1 surface): |η|, η², η³, η⁴ moments then one weight per band.
struct BandSpec {
  std::vector<double> edges;  // band edges in z (ascending); bands between consecutive edges
  double z_mean[2] = {0, 0};  // for η = z_mean − z
  bool moments = true;
  int bands() const { return int(edges.size()) - 1; }
  int width() const { return 2 * (4 + bands()); }
  int band_offset(int m) const { return m * (4 + bands()) + 4; }
};

// Adds ∫_{t0}^{t1} of the band integrands (weights in band `band`, or none for −1) to acc.
void band_piece(const Frame& F, const BandSpec& S, double t0, double t1, int band, double* acc) {
  if (!(t1 > t0)) return;
  const auto& L = patch::legendre10();
  thread_local std::vector<double> cuts;
  patch::meridian_pieces(F, t0, t1, cuts);
  const int nb = S.bands();
  for (std::size_t q = 0; q + 1 < cuts.size(); ++q)
    for (std::size_t i = 0; i < L.x.size(); ++i) {
      const double h = cuts[q + 1] - cuts[q];
      const double th = cuts[q] + h * 0.5 * (L.x[i] + 1.0);
      const double ct = std::cos(th), st = std::sin(th);
      const double pl = F.norm_p(ct), pn = F.a * ct + F.r, r2 = F.r * F.r;
      const double z = 1.0 - pl;
      const double w[2] = {r2 * pn / (pl * pl * pl), r2};
      const double s = 0.5 * h * L.w[i] * st;
      for (int m = 0; m < 2; ++m) {
        const int off = m * (4 + nb);
        if (S.moments) {
          const double eta = S.z_mean[m] - z, e2 = eta * eta;
          acc[off + 0] += s * w[m] * std::abs(eta);
          acc[off + 1] += s * w[m] * e2;
          acc[off + 2] += s * w[m] * e2 * eta;
          acc[off + 3] += s * w[m] * e2 * e2;
        }
        if (band >= 0) acc[off + 4 + band] += s * w[m];
      }
    }
}

// Depth-band weights and η moments under both measures.
struct BandIntegrand {
  static constexpr bool kSplitsArcs = true;
  const BandSpec& S;
  // Per patch: breakpoints 0 = b_0 < … < b_M = π in θ, the cumulative integrals at each, and the
  // band each piece belongs to, so G(θ) = C_i + ∫_{b_i}^θ.
  struct Data {
    std::vector<double> b;
    std::vector<std::vector<double>> cum;
    std::vector<int> band;
  };
  std::size_t width() const { return std::size_t(S.width()); }

  Data prepare(const Frame& F, std::uint32_t) const {
    Data M;
    M.b.push_back(0.0);
    auto theta_of_z = [&](double z, std::vector<double>& out) {
      if (!(F.a > 0)) return;
      const double c = ((1 - z) * (1 - z) - F.a * F.a - F.r * F.r) / (2 * F.a * F.r);
      if (c > -1 && c < 1) out.push_back(std::acos(c));
    };
    for (double e : S.edges) theta_of_z(e, M.b);
    if (S.moments) {
      theta_of_z(S.z_mean[0], M.b);
      theta_of_z(S.z_mean[1], M.b);
    }
    M.b.push_back(kPi);
    std::sort(M.b.begin(), M.b.end());
    M.b.erase(std::unique(M.b.begin(), M.b.end()), M.b.end());
    M.cum.assign(M.b.size(), std::vector<double>(width(), 0.0));
    M.band.assign(M.b.size(), -1);
    for (std::size_t i = 0; i + 1 < M.b.size(); ++i) {
      const double mid = 0.5 * (M.b[i] + M.b[i + 1]);
      const double z = 1.0 - F.norm_p(std::cos(mid));
      int band = -1;
      if (z >= S.edges.front() && z <= S.edges.back()) {
        band = int(std::upper_bound(S.edges.begin(), S.edges.end(), z) - S.edges.begin()) - 1;
        band = std::clamp(band, 0, S.bands() - 1);
      }
      M.band[i] = band;
      M.cum[i + 1] = M.cum[i];
      band_piece(F, S, M.b[i], M.b[i + 1], band, M.cum[i + 1].data());
    }
    return M;
  }

  void meridian(const Data& M, const Frame& F, const ArcPoint& a, double* g) const {
    std::size_t i = std::upper_bound(M.b.begin(), M.b.end(), a.theta) - M.b.begin();
    i = std::clamp<std::size_t>(i, 1, M.b.size() - 1) - 1;
    std::copy(M.cum[i].begin(), M.cum[i].end(), g);
    band_piece(F, S, M.b[i], std::min(a.theta, M.b[i + 1]), M.band[i], g);
  }

  void cuts(const Data& M, const Frame& F, const PatchArc& arc, std::vector<double>& c) const {
    for (std::size_t i = 1; i + 1 < M.b.size(); ++i) patch::latitude_crossings(F, arc, M.b[i], c);
  }

  void finish(const Data& M, const Frame&, const Patch& patch, double* sum, double*) const {
    if (!patch.antipole) return;
    const std::vector<double>& g = M.cum.back();
    for (std::size_t j = 0; j < g.size(); ++j) sum[j] += 2 * kPi * g[j];
  }
};

std::vector<double> band_sums(const OuterSurface& s, const BandSpec& S, double tol) {
  return patch::integrate_patches(s, BandIntegrand{S}, tol).sum;
}

// The medians of both measures from the band machinery (bracketed_median). The first round's
// bands are the same for both measures, so it is integrated once.
std::array<double, 2> exact_medians(const OuterSurface& s, const double total[2], double lo0, double hi0, double tol) {
  std::vector<double> first_sums;
  std::array<double, 2> median{};
  for (int m = 0; m < 2; ++m)
    median[m] = bracketed_median(total[m], lo0, hi0, [&](const std::vector<double>& edges, int round) {
      BandSpec S;
      S.moments = false;
      S.edges = edges;
      std::vector<double> v;
      if (round == 0) {
        if (first_sums.empty()) first_sums = band_sums(s, S, tol);
        v = first_sums;
      } else {
        v = band_sums(s, S, tol);
      }
      const int off = S.band_offset(m);
      return std::vector<double>(v.begin() + off, v.begin() + off + 1 + kMedianBands);
    });
  return median;
}


}  // namespace

ExactProfile exact_profile(const ParticleGeometry& g, const ExactOptions& o) {
  check_tol(o.tol);
  require(o.bins >= 1, "ExactOptions", "bins", "must be >= 1");
  if (o.range)
    require(std::isfinite(o.range->first) && std::isfinite(o.range->second) && o.range->first < o.range->second,
            "ExactOptions", "range", "must be finite with lo < hi");
  // The deepest point casts each of its candidates: refused at once where rays meet thousands of balls.
  require_overlap_bound(g.particle().spheres, g.source());
  const OuterSurface& s = g.surface();
  const Particle& p = g.normalised();
  ExactProfile r;
  r.graph = g.radial_graph();
  r.arcs = s.arcs.size();
  r.vertices = s.vertices.size();
  r.patches = s.integrable_patches();

  // Budget: an error tol·4π in ∫z dΩ is an error tol in z_mean.
  const double tol = o.tol * 4 * kPi;
  const patch::PatchSums s1 = patch::integrate_patches(s, SmoothIntegrand{}, tol);
  const double omega = s1.sum[kSolidAngle], area = s1.sum[kArea];
  r.hole_fraction = std::max(0.0, 1.0 - omega / (4 * kPi));
  r.z_min = 1.0 - outer_reach(p);
  const DeepestPoint dp = deepest_point(g.normalised_caster());
  r.z_max = dp.z;
  r.deepest_direction = dp.direction;
  r.solid_angle.total = omega;
  r.surface.total = area;
  r.solid_angle.z_mean = s1.sum[kZSolidAngle] / omega;
  r.surface.z_mean = s1.sum[kZArea] / area;
  r.solid_angle.z_mean_error = (s1.err[kZSolidAngle] + std::abs(r.solid_angle.z_mean) * s1.err[kSolidAngle]) / omega;
  r.surface.z_mean_error = (s1.err[kZArea] + std::abs(r.surface.z_mean) * s1.err[kArea]) / area;

  BandSpec S;
  const double lo = o.range ? o.range->first : std::min(0.0, r.z_min);
  const double hi = o.range ? o.range->second : r.z_max;
  S.edges = equal_edges(lo, hi, std::size_t(o.bins));  // a sphere: the one empty-range rule
  S.z_mean[0] = r.solid_angle.z_mean;
  S.z_mean[1] = r.surface.z_mean;
  r.edges = S.edges;
  const std::vector<double> v = band_sums(s, S, tol);
  MeasureStatistics* ms[2] = {&r.solid_angle, &r.surface};
  const double totals[2] = {r.solid_angle.total, r.surface.total};
  const auto medians = o.medians ? exact_medians(s, totals, std::min(0.0, r.z_min) - 1e-12, r.z_max + 1e-12, tol)
                                 : std::array<double, 2>{std::nan(""), std::nan("")};
  for (int m = 0; m < 2; ++m) {
    MeasureStatistics& st = *ms[m];
    const int off = m * (4 + o.bins);
    const double tot = st.total;
    st.iso.Sa = v[off] / tot;
    st.iso.Sq = std::sqrt(v[off + 1] / tot);
    st.z_std = st.iso.Sq;
    st.iso.Ssk = st.iso.Sq > 0 ? v[off + 2] / tot / std::pow(st.iso.Sq, 3) : std::nan("");
    st.iso.Sku = st.iso.Sq > 0 ? v[off + 3] / tot / std::pow(st.iso.Sq, 4) : std::nan("");
    st.iso.Sp = st.z_mean - r.z_min;
    st.iso.Sv = r.z_max - st.z_mean;
    st.iso.Sz = st.iso.Sp + st.iso.Sv;
    st.p.resize(o.bins);
    for (int j = 0; j < o.bins; ++j) st.p[j] = v[off + 4 + j] / tot;
    st.z_median = medians[m];
  }
  return r;
}

ExactProfile exact_profile(const Particle& p, const ExactOptions& o) {
  return exact_profile(ParticleGeometry(p), o);
}

}  // namespace qsphere
